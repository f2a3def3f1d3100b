// LunarLander-v3 world construction on Box2D 2.4.1. Ported from gymnasium/envs/box2d/lunar_lander.py
// v1.4.0, each pybox2d 2.3 call mapped to its Box2D 2.4.1 equivalent.
#include "envs/lunar_lander/lunar_world.h"

namespace mdqn::envs::lunar {

namespace {
b2Vec2 vec(double x, double y) { return b2Vec2(static_cast<float>(x), static_cast<float>(y)); }
}  // namespace

Terrain make_terrain(const std::array<double, kChunks + 1>& raw) {
  Terrain t;
  std::array<double, kChunks + 1> height = raw;
  for (int i = 0; i < kChunks; ++i) t.chunk_x[i] = kW / (kChunks - 1) * i;
  t.helipad_x1 = t.chunk_x[kChunks / 2 - 1];
  t.helipad_x2 = t.chunk_x[kChunks / 2 + 1];
  t.helipad_y = kH / 4;
  for (int i = kChunks / 2 - 2; i <= kChunks / 2 + 2; ++i) height[i] = t.helipad_y;
  // Python's height[i - 1] at i = 0 is height[-1] = height[11]; the 0.33 (not 1/3) is upstream's.
  for (int i = 0; i < kChunks; ++i) {
    const double prev = height[i == 0 ? kChunks : i - 1];
    t.smooth_y[i] = 0.33 * (prev + height[i] + height[i + 1]);
  }
  return t;
}

LunarWorld::LunarWorld(double gravity, const Terrain& terrain, double fx, double fy) : world_(vec(0.0, gravity)) {
  world_.SetContactListener(this);

  b2BodyDef moon_def;  // static, at the origin
  moon_ = world_.CreateBody(&moon_def);
  {
    b2EdgeShape base;
    base.SetTwoSided(vec(0, 0), vec(kW, 0));
    b2FixtureDef fd;  // upstream leaves friction at Box2D's default 0.2
    fd.shape = &base;
    moon_->CreateFixture(&fd);
  }
  for (int i = 0; i < kChunks - 1; ++i) {
    b2EdgeShape edge;
    edge.SetTwoSided(vec(terrain.chunk_x[i], terrain.smooth_y[i]), vec(terrain.chunk_x[i + 1], terrain.smooth_y[i + 1]));
    b2FixtureDef fd;
    fd.shape = &edge;
    fd.density = 0.0f;
    fd.friction = 0.1f;
    moon_->CreateFixture(&fd);
  }

  const double initial_x = kViewportW / kScale / 2;
  const double initial_y = kViewportH / kScale;
  b2BodyDef hull_def;
  hull_def.type = b2_dynamicBody;
  hull_def.position = vec(initial_x, initial_y);
  hull_def.angle = 0.0f;
  hull_ = world_.CreateBody(&hull_def);
  {
    b2Vec2 pts[6];
    for (int i = 0; i < 6; ++i) pts[i] = vec(kLanderPoly[i][0] / kScale, kLanderPoly[i][1] / kScale);
    b2PolygonShape poly;
    poly.Set(pts, 6);
    b2FixtureDef fd;
    fd.shape = &poly;
    fd.density = 5.0f;
    fd.friction = 0.1f;
    fd.restitution = 0.0f;
    fd.filter.categoryBits = 0x0010;
    fd.filter.maskBits = 0x0001;
    hull_->CreateFixture(&fd);
  }
  hull_->ApplyForceToCenter(vec(fx, fy), true);

  const int sides[2] = {-1, +1};
  for (int k = 0; k < 2; ++k) {
    const int i = sides[k];
    b2BodyDef leg_def;
    leg_def.type = b2_dynamicBody;
    leg_def.position = vec(initial_x - i * kLegAway / kScale, initial_y);
    leg_def.angle = static_cast<float>(i * 0.05);
    b2Body* leg = world_.CreateBody(&leg_def);
    b2PolygonShape box;
    box.SetAsBox(static_cast<float>(kLegW / kScale), static_cast<float>(kLegH / kScale));
    b2FixtureDef fd;
    fd.shape = &box;
    fd.density = 1.0f;
    fd.restitution = 0.0f;
    fd.filter.categoryBits = 0x0020;
    fd.filter.maskBits = 0x0001;
    leg->CreateFixture(&fd);

    b2RevoluteJointDef rjd;
    rjd.bodyA = hull_;
    rjd.bodyB = leg;
    rjd.localAnchorA = vec(0, 0);
    rjd.localAnchorB = vec(i * kLegAway / kScale, kLegDown / kScale);
    // pybox2d's joint-def constructor sets referenceAngle = angleB - angleA when given both
    // bodies; upstream relies on that silently, so it must be explicit here.
    rjd.referenceAngle = leg->GetAngle() - hull_->GetAngle();
    rjd.enableMotor = true;
    rjd.enableLimit = true;
    rjd.maxMotorTorque = static_cast<float>(kLegSpringTorque);
    rjd.motorSpeed = static_cast<float>(+0.3 * i);
    if (i == -1) {
      rjd.lowerAngle = static_cast<float>(+0.9 - 0.5);
      rjd.upperAngle = static_cast<float>(+0.9);
    } else {
      rjd.lowerAngle = static_cast<float>(-0.9);
      rjd.upperAngle = static_cast<float>(-0.9 + 0.5);
    }
    legs_[k] = leg;
    joints_[k] = static_cast<b2RevoluteJoint*>(world_.CreateJoint(&rjd));
  }
}

LunarWorld::~LunarWorld() {
  // Upstream detaches the listener before destroying bodies, so no EndContact fires on teardown.
  world_.SetContactListener(nullptr);
}

void LunarWorld::BeginContact(b2Contact* contact) {
  const b2Body* a = contact->GetFixtureA()->GetBody();
  const b2Body* b = contact->GetFixtureB()->GetBody();
  if (a == hull_ || b == hull_) game_over_ = true;
  for (int k = 0; k < 2; ++k)
    if (a == legs_[k] || b == legs_[k]) leg_contact_[k] = true;
}

void LunarWorld::EndContact(b2Contact* contact) {
  const b2Body* a = contact->GetFixtureA()->GetBody();
  const b2Body* b = contact->GetFixtureB()->GetBody();
  for (int k = 0; k < 2; ++k)
    if (a == legs_[k] || b == legs_[k]) leg_contact_[k] = false;
}

}  // namespace mdqn::envs::lunar
