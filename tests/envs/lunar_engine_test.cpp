// LunarLander-v3: engine-dependent checks against figures measured by an independent implementation
// on this same Debian Box2D 2.4.1 ("the spec's" in the case names).
#include <catch2/catch.hpp>

#include <cmath>

#include "tests/envs/lunar_test_util.h"

using namespace mdqn::envs;
using namespace mdqn::testing;

TEST_CASE("LunarLander engine: seed-0 reset observation equals the spec's 2.4.1 and 2.3 vectors", "[envs][lunar]") {
  LunarLander env;
  const auto obs = env.reset(0);
  const double box2d_241[8] = {0.005706, 1.399032, 0.577976, -0.528327, -0.006597, -0.130743, 0, 0};
  const double box2d_23[8] = {0.005706, 1.399034, 0.577965, -0.528300, -0.006605, -0.130918, 0, 0};
  for (int i = 0; i < 8; ++i) {
    CAPTURE(i);
    // The spec prints 6 decimals, so 1e-6 here is the printing's rounding.
    CHECK(obs[i] == Approx(box2d_241[i]).margin(1e-6));
    CHECK(obs[i] == Approx(box2d_23[i]).margin(1e-3));
  }
}

TEST_CASE("LunarLander engine: reset observations over 10000 seeds stay inside the spec's ranges", "[envs][lunar]") {
  LunarLander env;
  const double lo[6] = {-0.0080, 1.398, -0.8085, -0.564, -0.0093, -0.183};
  const double hi[6] = {0.0080, 1.422, 0.8085, 0.511, 0.0093, 0.183};
  // Half a unit of the last digit the spec prints for each bound.
  const double margin[6] = {5e-5, 5e-4, 5e-5, 5e-4, 5e-5, 5e-4};
  int outside = 0;
  for (uint64_t seed = 0; seed < 10000; ++seed) {
    const auto obs = env.reset(seed);
    for (int i = 0; i < 6; ++i)
      if (obs[i] < lo[i] - margin[i] || obs[i] > hi[i] + margin[i]) ++outside;
    if (obs[6] != 0.0f || obs[7] != 0.0f) ++outside;
  }
  CHECK(outside == 0);
}

TEST_CASE("LunarLander engine: heuristic returns of seeds 0..9 reproduce the spec's 2.4.1 list", "[envs][lunar]") {
  // Measured on Debian Box2D 2.4.1 by an independent implementation; seed 8 crashes.
  const double expected[10] = {300.26, 262.52, 254.78, 242.55, 265.81, 277.94, 318.51, 248.59, -74.77, 308.75};
  LunarLander env;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    CAPTURE(seed);
    CHECK(lunar_episode(env, seed, LunarPolicy::kHeuristic, nullptr).ret == Approx(expected[seed]).margin(0.006));
  }
  // Upstream's unit test: seed 1 scores more than 100.
  CHECK(lunar_episode(env, 1, LunarPolicy::kHeuristic, nullptr).ret > 100.0);
}

TEST_CASE("LunarLander engine: soft landings come to rest with zero velocity, on the ground", "[envs][lunar]") {
  LunarLander env;
  int landings = 0;
  for (uint64_t seed = 0; seed < 150; ++seed) {
    std::vector<float> obs = env.reset(seed);
    int64_t first_contact = -1;
    for (int64_t t = 1;; ++t) {
      const StepResult r = env.step(lunar::heuristic_action(obs));
      obs = r.observation;
      if (first_contact < 0 && (obs[6] != 0.0f || obs[7] != 0.0f)) first_contact = t;
      if (!(r.terminated || r.truncated)) continue;
      if (r.terminated && r.reward == 100.0) {
        CAPTURE(seed, t, first_contact);
        ++landings;
        // Box2D zeroes an island's velocities when it falls asleep.
        CHECK(obs[2] == 0.0f);
        CHECK(obs[3] == 0.0f);
        CHECK(obs[5] == 0.0f);
        REQUIRE(first_contact > 0);
        CHECK(t - first_contact >= 25);  // sleeping takes 0.5 s = 25 steps at rest
        if (std::abs(obs[0]) <= 0.2f) CHECK(std::abs(obs[1]) < 0.03f);
        bool touching = false;
        for (int k = 0; k < 2; ++k)
          for (b2ContactEdge* e = env.world()->leg(k)->GetContactList(); e; e = e->next)
            touching = touching || (e->other == env.world()->moon() && e->contact->IsTouching());
        CHECK(touching);
      }
      break;
    }
  }
  CHECK(landings > 120);
}

TEST_CASE("LunarLander engine: engines push and spin the craft as the spec says", "[envs][lunar]") {
  for (uint64_t seed : {0ull, 3ull, 42ull}) {
    CAPTURE(seed);
    // Same seed, same dispersion draws: only the action differs from the no-op reference.
    LunarLander noop, left, main, right;
    for (LunarLander* e : {&noop, &left, &main, &right}) e->reset(seed);
    const StepResult r0 = noop.step(0), r1 = left.step(1), r2 = main.step(2), r3 = right.step(3);
    const auto& s0 = noop.state();
    CHECK(left.state()[2] < s0[2]);   // action 1: toward -x ...
    CHECK(left.state()[5] > s0[5]);   // ... and counter-clockwise
    CHECK(right.state()[2] > s0[2]);  // action 3: the mirror image
    CHECK(right.state()[5] < s0[5]);
    const double dvy = (main.state()[3] - s0[3]) / (lunar::kH / 2 / lunar::kFps);
    CHECK(dvy == Approx(0.35).margin(0.175));
    // Fuel: the shaping terms are the same function of state, so the cost shows as the offset.
    CHECK(r2.reward - (main.shaping() - noop.shaping()) - r0.reward == Approx(-0.3).margin(1e-9));
    CHECK(r1.reward - (left.shaping() - noop.shaping()) - r0.reward == Approx(-0.03).margin(1e-9));
    CHECK(r3.reward - (right.shaping() - noop.shaping()) - r0.reward == Approx(-0.03).margin(1e-9));
  }
}

TEST_CASE("LunarLander engine: a hovering heuristic episode is truncated at agent step 1000", "[envs][lunar]") {
  // Seed 33 never comes to rest under the heuristic on Box2D 2.4.1 (found with mdqn rollout).
  LunarLander env;
  const LunarEpisode e = lunar_episode(env, 33, LunarPolicy::kHeuristic, nullptr);
  CHECK(e.length == 1000);
  CHECK(e.truncated);
  CHECK_FALSE(e.terminated);
  CHECK(env.elapsed_steps() == 1000);
}
