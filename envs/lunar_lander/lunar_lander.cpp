// LunarLander-v3 reset/step on Box2D 2.4.1, following gymnasium/envs/box2d/lunar_lander.py v1.4.0.
// Maths in double, narrowed to float only at the Box2D boundary.
#include "envs/lunar_lander/lunar_lander.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include "envs/lunar_lander/lunar_heuristic.h"
#include "envs/option_layer.h"

namespace mdqn::envs {

using namespace lunar;

namespace {
b2Vec2 vec(double x, double y) { return b2Vec2(static_cast<float>(x), static_cast<float>(y)); }
}  // namespace

void LunarLanderOptions::visit(fields::FieldVisitor& v) {
  // Upstream asserts -12 < gravity < 0: an open interval.
  v.field("gravity", gravity, fields::open_range(-12.0, 0.0), "m/s^2");
  v.field("enable_wind", enable_wind, "wind force and turbulence torque while no leg touches the ground");
  v.field("wind_power", wind_power, fields::in_range(0.0, 1e6), "N (upstream recommends [0, 20])");
  v.field("turbulence_power", turbulence_power, fields::in_range(0.0, 1e6), "N*m (upstream recommends [0, 2])");
  v.field("max_episode_steps", max_episode_steps, fields::int_range(1, int64_t{1} << 40),
          "TimeLimit: truncated on this agent step after reset");
}

LunarLanderOptions parse_lunar_lander_options(const EnvOptions& options) {
  LunarLanderOptions o;
  read_options("LunarLander-v3", options, o);
  return o;
}

LunarLander::LunarLander(LunarLanderOptions options) : options_(options) { check_options("LunarLander-v3", options_); }

std::vector<std::string> LunarLander::action_names() const {
  return {"noop", "left_engine", "main_engine", "right_engine"};
}

int64_t LunarLander::heuristic_action(const std::vector<float>& observation) const {
  return lunar::heuristic_action(observation);
}

NumpyRng& LunarLander::rng() {
  if (!rng_) throw std::logic_error("LunarLander-v3: the generator exists only after a reset");
  return *rng_;
}

std::vector<float> LunarLander::reset(uint64_t seed) {
  rng_.emplace(seed);
  return start_episode();
}

std::vector<float> LunarLander::reset_unseeded() {
  if (!rng_) {
    std::random_device rd;
    const uint64_t seed = (static_cast<uint64_t>(rd()) << 32) | rd();
    rng_.emplace(seed);
  }
  return start_episode();
}

std::vector<float> LunarLander::start_episode() {
  world_.reset();  // the old world (and its listener) goes first, as upstream's _destroy()
  // Every draw into a named local, in upstream's order: never two draws in one call's arguments.
  std::array<double, kChunks + 1> heights{};
  for (double& h : heights) h = rng_->uniform(0.0, kH / 2);
  const double fx = rng_->uniform(-kInitialRandom, kInitialRandom);
  const double fy = rng_->uniform(-kInitialRandom, kInitialRandom);
  if (options_.enable_wind) {
    wind_idx_ = rng_->integers(-9999, 9999);
    torque_idx_ = rng_->integers(-9999, 9999);
  }
  terrain_ = make_terrain(heights);
  world_ = std::make_unique<LunarWorld>(options_.gravity, terrain_, fx, fy);
  prev_shaping_.reset();
  elapsed_steps_ = 0;
  return physics_step(kNoop).observation;
}

StepResult LunarLander::step(int64_t action) {
  check_action(id(), action, num_actions());
  if (!world_) throw std::logic_error("LunarLander-v3: step() called before reset()");
  StepResult r = physics_step(static_cast<int>(action));
  ++elapsed_steps_;
  if (elapsed_steps_ >= options_.max_episode_steps) r.truncated = true;
  return r;
}

StepResult LunarLander::physics_step(int action) {
  b2Body* hull = world_->hull();
  if (options_.enable_wind && !(world_->leg_contact(0) || world_->leg_contact(1))) {
    const double wi = static_cast<double>(wind_idx_);
    const double wind_mag = std::tanh(std::sin(0.02 * wi) + std::sin(M_PI * 0.01 * wi)) * options_.wind_power;
    ++wind_idx_;
    hull->ApplyForceToCenter(vec(wind_mag, 0.0), true);
    const double ti = static_cast<double>(torque_idx_);
    const double torque_mag = std::tanh(std::sin(0.02 * ti) + std::sin(M_PI * 0.01 * ti)) * options_.turbulence_power;
    ++torque_idx_;
    hull->ApplyTorque(static_cast<float>(torque_mag), true);
  }

  const double angle = hull->GetAngle();
  const double tip0 = std::sin(angle), tip1 = std::cos(angle);
  const double side0 = -tip1, side1 = tip0;
  // Two dispersion draws on every step, whatever the action (as upstream's step).
  const double d0 = rng_->uniform(-1.0, +1.0) / kScale;
  const double d1 = rng_->uniform(-1.0, +1.0) / kScale;

  double m_power = 0.0;
  if (action == kMainEngine) {
    m_power = 1.0;
    const double len = kMainEngineYLocation / kScale + 2 * d0;
    const double ox = tip0 * len + side0 * d1;
    const double oy = -tip1 * len - side1 * d1;
    const b2Vec2 pos = hull->GetPosition();
    const double px = pos.x + ox, py = pos.y + oy;
    hull->ApplyLinearImpulse(vec(-ox * kMainEnginePower * m_power, -oy * kMainEnginePower * m_power), vec(px, py), true);
  }
  double s_power = 0.0;
  if (action == kLeftEngine || action == kRightEngine) {
    const int direction = action - 2;
    s_power = 1.0;
    const double lateral = 3 * d1 + direction * kSideEngineAway / kScale;
    const double ox = tip0 * d0 + side0 * lateral;
    const double oy = -tip1 * d0 - side1 * lateral;
    const b2Vec2 pos = hull->GetPosition();
    // Upstream mixes 17 px (x) with SIDE_ENGINE_HEIGHT (y) here; kept, so torque depends on angle.
    const double px = pos.x + ox - tip0 * 17 / kScale;
    const double py = pos.y + oy + tip1 * kSideEngineHeight / kScale;
    hull->ApplyLinearImpulse(vec(-ox * kSideEnginePower * s_power, -oy * kSideEnginePower * s_power), vec(px, py), true);
  }

  world_->world().Step(static_cast<float>(1.0 / kFps), kVelocityIterations, kPositionIterations);

  const b2Vec2 pos = hull->GetPosition();
  const b2Vec2 vel = hull->GetLinearVelocity();
  std::array<double, 8>& s = state_;
  s[0] = (pos.x - kViewportW / kScale / 2) / (kViewportW / kScale / 2);
  s[1] = (pos.y - (terrain_.helipad_y + kLegDown / kScale)) / (kViewportH / kScale / 2);
  s[2] = vel.x * (kViewportW / kScale / 2) / kFps;
  s[3] = vel.y * (kViewportH / kScale / 2) / kFps;
  s[4] = hull->GetAngle();
  s[5] = 20.0 * hull->GetAngularVelocity() / kFps;
  s[6] = world_->leg_contact(0) ? 1.0 : 0.0;
  s[7] = world_->leg_contact(1) ? 1.0 : 0.0;

  const double shaping = -100 * std::sqrt(s[0] * s[0] + s[1] * s[1]) - 100 * std::sqrt(s[2] * s[2] + s[3] * s[3]) -
                         100 * std::abs(s[4]) + 10 * s[6] + 10 * s[7];
  double reward = 0.0;
  if (prev_shaping_) reward = shaping - *prev_shaping_;
  prev_shaping_ = shaping;
  reward -= m_power * 0.30;
  reward -= s_power * 0.03;

  StepResult r;
  // The terminal reward replaces the step reward; a sleeping hull (+100) overrides a crash.
  if (world_->game_over() || std::abs(s[0]) >= 1.0) {
    r.terminated = true;
    reward = -100;
  }
  if (!hull->IsAwake()) {
    r.terminated = true;
    reward = +100;
  }
  r.reward = reward;
  r.observation.resize(8);
  for (int i = 0; i < 8; ++i) r.observation[i] = static_cast<float>(s[i]);
  return r;
}

}  // namespace mdqn::envs
