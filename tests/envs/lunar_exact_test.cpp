// LunarLander-v3: the checks that hold exactly on any Box2D version.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <set>
#include <stdexcept>

#include "envs/registry.h"
#include "tests/envs/lunar_test_util.h"

using namespace mdqn::envs;
using mdqn::testing::lunar_shaping;

namespace {
std::array<double, 12> seed0_heights() {
  NumpyRng rng(0);
  std::array<double, 12> h{};
  for (double& v : h) v = rng.uniform(0.0, lunar::kH / 2);
  return h;
}
}  // namespace

TEST_CASE("LunarLander: seed-0 draws give the spec's heights, force and dispersion", "[envs][lunar]") {
  NumpyRng rng(0);
  const double heights[12] = {4.246411, 1.798578, 0.273157, 0.110184, 5.421802, 6.085037,
                              4.044239, 4.863310, 3.624167, 6.233816, 5.439024, 0.018257};
  for (double h : heights) CHECK(rng.uniform(0.0, lunar::kH / 2) == Approx(h).margin(1e-6));
  CHECK(rng.uniform(-1000, 1000) == Approx(714.808553175).margin(1e-9));
  CHECK(rng.uniform(-1000, 1000) == Approx(-932.828849389).margin(1e-9));
  CHECK(rng.uniform(-1, 1) == Approx(0.459310893).margin(1e-9));
  CHECK(rng.uniform(-1, 1) == Approx(-0.648688759).margin(1e-9));
}

TEST_CASE("LunarLander: reset consumes 16 doubles and every step 2, whatever the action", "[envs][lunar]") {
  LunarLander env;
  for (uint64_t seed : {0ull, 7ull, 123456789ull}) {
    env.reset(seed);
    NumpyRng ref(seed);
    for (int i = 0; i < 16; ++i) ref.random();
    CHECK(env.rng().random() == ref.random());  // both advance by one: keep them aligned below
    for (int64_t a : {0, 1, 2, 3, 2, 0}) {
      env.step(a);
      ref.random();
      ref.random();
      CHECK(env.rng().random() == ref.random());
    }
  }
}

TEST_CASE("LunarLander: terrain has 11 moon edges at x = 0..20 with the pad at y = 3.3", "[envs][lunar]") {
  const auto h = seed0_heights();
  const lunar::Terrain t = lunar::make_terrain(h);
  CHECK(t.helipad_x1 == 8.0);
  CHECK(t.helipad_x2 == 12.0);
  for (int i = 4; i <= 6; ++i) CHECK(t.smooth_y[i] == 0.33 * (3 * (lunar::kH / 4)));
  CHECK(static_cast<float>(t.smooth_y[5]) == static_cast<float>(0.99 * 40.0 / 12.0));
  // Python's h[-1]: smooth_y[0] and smooth_y[10] both use h[11].
  CHECK(t.smooth_y[0] == 0.33 * (h[11] + h[0] + h[1]));
  CHECK(t.smooth_y[10] == 0.33 * (h[9] + h[10] + h[11]));

  LunarLander env;
  env.reset(0);
  const b2Body* moon = env.world()->moon();
  int fixtures = 0;
  std::set<float> xs;
  bool base_seen = false;
  for (const b2Fixture* f = moon->GetFixtureList(); f; f = f->GetNext()) {
    ++fixtures;
    REQUIRE(f->GetType() == b2Shape::e_edge);
    const auto* e = static_cast<const b2EdgeShape*>(f->GetShape());
    CHECK_FALSE(e->m_oneSided);
    if (e->m_vertex1.y == 0.0f && e->m_vertex2.y == 0.0f) {
      base_seen = true;
      CHECK(f->GetFriction() == 0.2f);
      continue;
    }
    CHECK(f->GetFriction() == 0.1f);
    xs.insert(e->m_vertex1.x);
    xs.insert(e->m_vertex2.x);
    if (e->m_vertex1.x >= 8.0f && e->m_vertex2.x <= 12.0f) {
      CHECK(e->m_vertex1.y == static_cast<float>(env.terrain().smooth_y[5]));
      CHECK(e->m_vertex2.y == static_cast<float>(env.terrain().smooth_y[5]));
    }
  }
  CHECK(fixtures == 11);
  CHECK(base_seen);
  CHECK(xs == std::set<float>{0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20});
}

TEST_CASE("LunarLander: spawn poses, joint reference angles and masses before the first step", "[envs][lunar]") {
  lunar::LunarWorld w(-10.0, lunar::make_terrain(seed0_heights()), 0.0, 0.0);
  const float h = static_cast<float>(lunar::kH);
  CHECK(w.hull()->GetPosition() == b2Vec2(10.0f, h));
  CHECK(w.hull()->GetAngle() == 0.0f);
  CHECK(w.leg(0)->GetPosition().x == Approx(10.6667).margin(1e-4));
  CHECK(w.leg(0)->GetPosition().y == h);
  CHECK(w.leg(0)->GetAngle() == -0.05f);
  CHECK(w.leg(1)->GetPosition().x == Approx(9.3333).margin(1e-4));
  CHECK(w.leg(1)->GetAngle() == 0.05f);
  CHECK(w.joint(0)->GetReferenceAngle() == -0.05f);
  CHECK(w.joint(1)->GetReferenceAngle() == 0.05f);
  CHECK(w.joint(0)->GetLowerLimit() == 0.4f);
  CHECK(w.joint(0)->GetUpperLimit() == 0.9f);
  CHECK(w.joint(1)->GetLowerLimit() == -0.9f);
  CHECK(w.joint(1)->GetUpperLimit() == -0.4f);
  CHECK(w.joint(0)->GetMotorSpeed() == -0.3f);
  CHECK(w.joint(1)->GetMotorSpeed() == 0.3f);
  CHECK(w.hull()->GetMass() == Approx(4.81667).epsilon(1e-5));
  CHECK(w.leg(0)->GetMass() == Approx(0.071111).epsilon(1e-5));
  CHECK(w.leg(1)->GetMass() == Approx(0.071111).epsilon(1e-5));
  CHECK(w.world().GetBodyCount() == 4);
  CHECK(w.world().GetJointCount() == 2);
}

TEST_CASE("LunarLander: API shape, invalid actions and the reset step", "[envs][lunar]") {
  LunarLander env;
  CHECK(env.id() == "LunarLander-v3");
  CHECK(env.observation_shape() == std::vector<int64_t>{8});
  CHECK(env.num_actions() == 4);
  CHECK_THROWS_AS(env.step(0), std::logic_error);
  const auto obs = env.reset(0);
  REQUIRE(obs.size() == 8);
  // The hull spawns at y = H, i.e. obs y = 1.41; reset returns the state after one physics step.
  CHECK(obs[1] < 1.405f);
  CHECK(obs[2] != 0.0f);
  CHECK(env.elapsed_steps() == 0);
  CHECK_THROWS_WITH(env.step(4), Catch::Contains("invalid action 4") && Catch::Contains("[0, 3]"));
  CHECK_THROWS_AS(env.step(-1), std::invalid_argument);
  CHECK_THROWS_WITH(make("LunarLander-v3", {{"gravity", "-12"}}), Catch::Contains("gravity") && Catch::Contains("(-12, 0)"));
  CHECK_THROWS_WITH(make("LunarLander-v3", {{"gravty", "-5"}}), Catch::Contains("unknown key"));
  CHECK(make("LunarLander-v3")->id() == "LunarLander-v3");
}

TEST_CASE("LunarLander: reward equals the shaping difference minus fuel, terminal rewards are +-100", "[envs][lunar]") {
  LunarLander env;
  NumpyRng actions(3);
  for (uint64_t seed = 0; seed < 20; ++seed) {
    env.reset(seed);
    const double reset_shaping = lunar_shaping(env.state());
    double prev = reset_shaping, ret = 0.0, fuel = 0.0, last_shaping = reset_shaping;
    while (true) {
      const int64_t a = seed < 10 ? actions.integers(0, 4) : lunar::heuristic_action(
          std::vector<float>(env.state().begin(), env.state().end()));
      const StepResult r = env.step(a);
      const double cost = a == 2 ? 0.3 : (a == 1 || a == 3) ? 0.03 : 0.0;
      const double shaping = lunar_shaping(env.state());
      ret += r.reward;
      if (r.terminated) {
        CHECK((r.reward == 100.0 || r.reward == -100.0));
        // Shaping identity: return = shaping(T-1) - shaping(reset) - fuel(1..T-1) +- 100.
        CHECK(ret == Approx(last_shaping - reset_shaping - fuel + r.reward).margin(1e-9));
        break;
      }
      CHECK(r.reward == Approx(shaping - prev - cost).margin(1e-9));
      REQUIRE_FALSE(r.truncated);
      prev = last_shaping = shaping;
      fuel += cost;
    }
  }
}

TEST_CASE("LunarLander: leaving the screen ends the episode with -100", "[envs][lunar]") {
  LunarLander env;
  env.reset(0);
  env.world()->hull()->SetTransform(b2Vec2(21.0f, 10.0f), 0.0f);
  const StepResult r = env.step(0);
  CHECK(r.observation[0] >= 1.0f);
  CHECK(r.terminated);
  CHECK(r.reward == -100.0);
}

TEST_CASE("LunarLander: a hull contact latches game over and every later step returns -100", "[envs][lunar]") {
  LunarLander env;
  env.reset(0);
  CHECK_FALSE(env.world()->game_over());
  // The hull's bottom is 10 px below its origin: at y = 3.5 it overlaps the pad (y = 3.3).
  env.world()->hull()->SetTransform(b2Vec2(10.0f, 3.5f), 0.0f);
  const StepResult r = env.step(0);
  CHECK(env.world()->game_over());
  CHECK(r.terminated);
  CHECK(r.reward == -100.0);
  const StepResult again = env.step(2);
  CHECK(again.terminated);
  CHECK((again.reward == -100.0 || again.reward == 100.0));
}

TEST_CASE("LunarLander: a sleeping hull gives +100 and overrides the out-of-screen -100", "[envs][lunar]") {
  LunarLander env;
  for (bool out : {false, true}) {
    env.reset(1);
    lunar::LunarWorld* w = env.world();
    if (out) w->hull()->SetTransform(b2Vec2(25.0f, 10.0f), 0.0f);
    // The whole island must sleep: an awake leg would wake the hull through its joint.
    for (b2Body* b : {w->hull(), w->leg(0), w->leg(1)}) b->SetAwake(false);
    const StepResult r = env.step(0);
    CAPTURE(out);
    CHECK(r.terminated);
    CHECK(r.reward == 100.0);
    CHECK((r.observation[0] >= 1.0f) == out);
  }
}

TEST_CASE("LunarLander: truncation on the max_episode_steps-th agent step, the reset step not counted", "[envs][lunar]") {
  auto env = make("LunarLander-v3", {{"max_episode_steps", "5"}});
  env->reset(0);
  for (int t = 1; t <= 4; ++t) CHECK_FALSE(env->step(2).truncated);
  const StepResult r = env->step(2);
  CHECK(r.truncated);
  CHECK_FALSE(r.terminated);
}

namespace {
uint64_t fnv(uint64_t h, const void* p, size_t n) {
  const auto* b = static_cast<const unsigned char*>(p);
  for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}
uint64_t trajectory_hash(LunarLander& env, uint64_t seed) {
  std::vector<float> obs = env.reset(seed);
  uint64_t h = fnv(14695981039346656037ull, obs.data(), obs.size() * sizeof(float));
  for (int t = 0; t < 1000; ++t) {
    const StepResult r = env.step(lunar::heuristic_action(obs));
    obs = r.observation;
    h = fnv(h, obs.data(), obs.size() * sizeof(float));
    h = fnv(h, &r.reward, sizeof(r.reward));
    const unsigned char flags = (r.terminated ? 1 : 0) | (r.truncated ? 2 : 0);
    h = fnv(h, &flags, 1);
    if (r.terminated || r.truncated) break;
  }
  return h;
}
}  // namespace

TEST_CASE("LunarLander: the same seed replays bit for bit after other episodes and seeds", "[envs][lunar]") {
  LunarLander fresh;
  const uint64_t reference = trajectory_hash(fresh, 5);
  LunarLander reused;
  NumpyRng actions(11);
  for (uint64_t seed : {1ull, 2ull, 99ull}) {
    reused.reset(seed);
    for (int t = 0; t < 40; ++t)
      if (reused.step(actions.integers(0, 4)).terminated) break;
  }
  CHECK(trajectory_hash(reused, 5) == reference);
  CHECK(trajectory_hash(reused, 5) == reference);
  CHECK(trajectory_hash(fresh, 6) != reference);
}

TEST_CASE("LunarLander: the world holds moon, hull and two legs only, episode after episode", "[envs][lunar]") {
  LunarLander env;
  NumpyRng actions(2);
  for (uint64_t seed = 0; seed < 5; ++seed) {
    env.reset(seed);
    for (int t = 0; t < 200; ++t) {
      const StepResult r = env.step(actions.integers(0, 4));
      REQUIRE(env.world()->world().GetBodyCount() == 4);
      if (r.terminated) break;
    }
    CHECK(env.world()->world().GetJointCount() == 2);
  }
}
