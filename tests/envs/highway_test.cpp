// highway-fast-v0 contract, invariants and golden vectors recorded from highway-env 1.12.1.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include "envs/highway/highway_config.h"
#include "envs/highway/highway_env.h"
#include "envs/highway/highway_render.h"
#include "envs/numpy_rng/numpy_rng.h"
#include "envs/registry.h"

using mdqn::envs::StepResult;
using mdqn::envs::highway::HighwayConfig;
using mdqn::envs::highway::HighwayEnv;

namespace {
HighwayConfig empty_road(int lane) {
  HighwayConfig c;
  c.vehicles_count = 0;
  c.initial_lane_id = lane;
  return c;
}

uint64_t fnv1a(uint64_t h, const void* data, size_t n) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

struct EpisodeStats {
  double ret = 0;
  int length = 0;
  bool crashed = false;
};

template <class Policy>
EpisodeStats run(HighwayEnv& env, uint64_t seed, Policy policy) {
  env.reset(seed);
  EpisodeStats s;
  for (;;) {
    const StepResult r = env.step(policy());
    s.ret += r.reward;
    ++s.length;
    if (r.terminated || r.truncated) {
      s.crashed = r.terminated;
      return s;
    }
  }
}
}  // namespace

TEST_CASE("highway-fast-v0: registered with a 5x5 observation and the 5 meta-actions", "[envs][highway]") {
  auto env = mdqn::envs::make("highway-fast-v0");
  CHECK(env->id() == "highway-fast-v0");
  CHECK(env->observation_shape() == std::vector<int64_t>{5, 5});
  CHECK(env->num_actions() == 5);
  CHECK(env->action_names() == std::vector<std::string>{"LANE_LEFT", "IDLE", "LANE_RIGHT", "FASTER", "SLOWER"});
  CHECK(env->reset(0).size() == 25);
  CHECK_THROWS_WITH(env->step(5), Catch::Contains("invalid action 5"));
  CHECK_THROWS_AS(env->step(-1), std::invalid_argument);
}

TEST_CASE("highway-fast-v0: step before reset is refused", "[envs][highway]") {
  HighwayEnv env;
  CHECK_THROWS_WITH(env.step(1), Catch::Contains("before reset"));
}

TEST_CASE("highway-fast-v0: bad options name the key and the expected range", "[envs][highway]") {
  CHECK_THROWS_WITH(mdqn::envs::make("highway-fast-v0", {{"vehicles_count", "-3"}}),
                    Catch::Contains("vehicles_count") && Catch::Contains("got '-3'"));
  CHECK_THROWS_WITH(mdqn::envs::make("highway-fast-v0", {{"lanes", "3"}}), Catch::Contains("unknown key"));
  CHECK_THROWS_WITH(mdqn::envs::make("highway-fast-v0", {{"initial_lane_id", "3"}}),
                    Catch::Contains("initial_lane_id") && Catch::Contains("[0, 2]"));
  auto env = mdqn::envs::make("highway-fast-v0", {{"lanes_count", "4"}, {"vehicles_count", "50"}, {"duration", "40"}});
  CHECK(env->reset(1).size() == 25);
}

TEST_CASE("highway-fast-v0: options read as the config reader reads YAML values", "[envs][highway]") {
  using mdqn::envs::highway::highway_config_from_options;
  // reward_speed_range takes a flow list and the plain "low,high" and "low high" forms.
  for (const char* text : {"[10, 25]", "10,25", "10 25", " 10, 25 "})
    CHECK(highway_config_from_options({{"reward_speed_range", text}}).reward_speed_range == std::vector<double>{10, 25});
  CHECK_THROWS_WITH(highway_config_from_options({{"reward_speed_range", "[10, x]"}}),
                    Catch::Contains("reward_speed_range: expected a list of numbers, got element 'x'"));
  // Integers accept integral floating forms (2e1) but not 1.5; numbers must be finite.
  CHECK(highway_config_from_options({{"vehicles_count", "2e1"}}).vehicles_count == 20);
  CHECK_THROWS_WITH(highway_config_from_options({{"vehicles_count", "1.5"}}),
                    Catch::Contains("vehicles_count: expected an integer, got '1.5'"));
  CHECK_THROWS_WITH(highway_config_from_options({{"duration", ".inf"}}),
                    Catch::Contains("duration: expected a finite number, got '.inf'"));
  CHECK_THROWS_WITH(highway_config_from_options({{"duration", "[1, 2]"}}),
                    Catch::Contains("duration: expected a finite number, got a list '[1, 2]'"));
  CHECK_THROWS_WITH(highway_config_from_options({{"normalize_reward", "yes"}}),
                    Catch::Contains("normalize_reward: expected true or false, got 'yes'"));
  // Every issue at once, each with its key (experiment_config.cpp maps them to file:line).
  try {
    highway_config_from_options({{"lanes_count", "0"}, {"lanes", "3"}});
    FAIL("expected EnvOptionError");
  } catch (const mdqn::envs::EnvOptionError& e) {
    REQUIRE(e.issues().size() == 2);
    CHECK(e.issues()[0].key == "lanes_count");
    CHECK(e.issues()[0].message == "expected an integer in [1, 10], got '0'");
    CHECK(e.issues()[1].key == "lanes");
  }
}

TEST_CASE("highway-fast-v0: reset state of seed 0 equals upstream's (G2)", "[envs][highway]") {
  HighwayEnv env;
  const auto obs = env.reset(0);
  const auto& v = env.vehicles();
  REQUIRE(v.size() == 21);
  CHECK(v[0].x == Approx(150.821943221).margin(1e-9));
  CHECK(v[0].y == 8.0);
  CHECK(v[1].x == Approx(171.385719011).margin(1e-9));
  CHECK(v[1].speed == Approx(21.122920572).margin(1e-9));
  CHECK(v[1].delta == Approx(4.313270239).margin(1e-9));
  CHECK(v[1].timer == Approx(0.990486390).margin(1e-9));
  CHECK(v[20].x == Approx(626.911343321).margin(1e-9));
  const float want[10] = {1, .75411f, .666667f, .3125f, 0, 1, .102819f, -.333333f, -.048463f, 0};
  for (int i = 0; i < 10; ++i) CHECK(obs[static_cast<size_t>(i)] == Approx(want[i]).margin(1e-6));
}

TEST_CASE("highway-fast-v0: reset observations satisfy the structural checks (spec 18.3)", "[envs][highway]") {
  HighwayEnv env;
  for (uint64_t seed = 0; seed < 50; ++seed) {
    CAPTURE(seed);
    const auto o = env.reset(seed);
    CHECK(o[1] >= 0.7438f);
    CHECK(o[1] <= 0.7820f);
    const float lane_y = o[2] * 3.0f;
    CHECK(std::abs(lane_y - std::round(lane_y)) < 1e-5f);
    CHECK(o[3] == 0.3125f);
    CHECK(o[4] == 0.0f);
    for (int r = 1; r < 5; ++r) {
      CHECK(o[static_cast<size_t>(r * 5)] == 1.0f);
      CHECK(o[static_cast<size_t>(r * 5 + 1)] > 0.0f);
      CHECK(o[static_cast<size_t>(r * 5 + 4)] == 0.0f);
      if (r > 1) CHECK(o[static_cast<size_t>(r * 5 + 1)] > o[static_cast<size_t>((r - 1) * 5 + 1)]);
    }
  }
}

TEST_CASE("highway-fast-v0: the default episode of seed 0 reproduces upstream (G5)", "[envs][highway]") {
  HighwayEnv env;
  env.reset(0);
  const int64_t actions[9] = {1, 3, 1, 0, 1, 1, 2, 1, 4};
  const double rewards[9] = {0.866666667, 0.982441701, 0.997687796, 0.965891464, 0.966626458,
                             0.966661386, 0.999527302, 0.999999796, 0.066666667};
  double ret = 0;
  StepResult r;
  for (int t = 0; t < 9; ++t) {
    CAPTURE(t);
    r = env.step(actions[t]);
    ret += r.reward;
    CHECK(r.reward == Approx(rewards[t]).margin(1e-9));
    CHECK(r.terminated == (t == 8));
    CHECK_FALSE(r.truncated);
  }
  CHECK(env.vehicles()[0].x == Approx(402.387930).margin(1e-6));
  CHECK(env.vehicles()[0].speed == Approx(11.605332).margin(1e-6));
  CHECK(ret == Approx(7.812169).margin(1e-6));
  CHECK(env.reward_terms().collision == 1.0);
}

TEST_CASE("highway-fast-v0: empty road IDLE returns 24/25/26 over exactly 30 steps (spec 18.6)", "[envs][highway]") {
  for (int lane = 0; lane < 3; ++lane) {
    HighwayEnv env(empty_road(lane));
    env.reset(0);
    double ret = 0;
    for (int t = 1; t <= 30; ++t) {
      const StepResult r = env.step(1);
      ret += r.reward;
      CHECK_FALSE(r.terminated);
      CHECK(r.truncated == (t == 30));
      CHECK(env.vehicles()[0].speed == 25.0);
      CHECK(env.vehicles()[0].y == 4.0 * lane);
    }
    CHECK(ret == Approx(24.0 + lane).margin(1e-9));
  }
}

TEST_CASE("highway-fast-v0: lane change and speed response on an empty road (G3, G4)", "[envs][highway]") {
  SECTION("LANE_RIGHT from lane 0") {
    HighwayEnv env(empty_road(0));
    env.reset(0);
    CHECK(env.vehicles()[0].x == Approx(153.623088).margin(1e-6));
    const double rewards[3] = {0.832711385, 0.833332559, 0.833333333};
    for (int t = 0; t < 3; ++t) CHECK(env.step(t == 0 ? 2 : 1).reward == Approx(rewards[t]).margin(1e-9));
    CHECK(env.vehicles()[0].lane == 1);
  }
  SECTION("FASTER, IDLE, SLOWER, SLOWER") {
    HighwayConfig c;
    c.vehicles_count = 0;
    HighwayEnv env(c);
    env.reset(0);
    const int64_t actions[4] = {3, 1, 4, 4};
    const double speeds[4] = {29.341563786, 29.91329235, 25.647017923, 20.74364022};
    const double rewards[4] = {0.982441701, 0.997687796, 0.883920478, 0.753163739};
    const int indexes[4] = {2, 2, 1, 0};
    for (int t = 0; t < 4; ++t) {
      CAPTURE(t);
      CHECK(env.step(actions[t]).reward == Approx(rewards[t]).margin(1e-9));
      CHECK(env.vehicles()[0].speed == Approx(speeds[t]).margin(1e-8));
      CHECK(env.vehicles()[0].speed_index == indexes[t]);
    }
  }
  SECTION("lane actions at the road edge are no-ops") {
    for (int lane : {0, 2}) {
      HighwayEnv a(empty_road(lane)), b(empty_road(lane));
      a.reset(3);
      b.reset(3);
      for (int t = 0; t < 5; ++t) {
        a.step(lane == 0 ? 0 : 2);
        b.step(1);
        CHECK(a.vehicles()[0].x == b.vehicles()[0].x);
        CHECK(a.vehicles()[0].y == b.vehicles()[0].y);
      }
    }
  }
}

TEST_CASE("highway-fast-v0: same seed and actions give a bit-identical, pinned trajectory", "[envs][highway]") {
  auto trajectory_hash = [](uint64_t seed) {
    HighwayEnv env;
    mdqn::envs::NumpyRng actions(99);
    auto o = env.reset(seed);
    uint64_t h = fnv1a(1469598103934665603ull, o.data(), o.size() * sizeof(float));
    for (int t = 0; t < 30; ++t) {
      const StepResult r = env.step(actions.integers(0, 5));
      h = fnv1a(h, r.observation.data(), r.observation.size() * sizeof(float));
      h = fnv1a(h, &r.reward, sizeof(double));
      if (r.terminated || r.truncated) break;
    }
    return h;
  };
  const uint64_t h7 = trajectory_hash(7);
  CHECK(h7 == trajectory_hash(7));
  CHECK(h7 != trajectory_hash(8));
  // Pinned: a change here means the dynamics changed; rerun the parity tests before re-pinning.
  CHECK(h7 == 0xdbd5d86e4e0c19d4ull);
}

TEST_CASE("highway-fast-v0: reset without a seed continues the generator stream", "[envs][highway]") {
  HighwayEnv a, b;
  a.reset(5);
  const auto second = a.reset_unseeded();
  CHECK(second != b.reset(5));
  HighwayEnv c;
  c.reset(5);
  CHECK(c.reset_unseeded() == second);
}

TEST_CASE("highway-fast-v0: rewards, lengths and scripted-policy returns match upstream statistics (spec 16.1)",
          "[envs][highway]") {
  HighwayEnv env;
  mdqn::envs::NumpyRng action_rng(12345);
  struct Row {
    const char* name;
    int action;  // -1 = uniform random from one stream across episodes
    double mean;
  };
  // Upstream's means over reset(seed=i), i = 0..199; our port is bit-exact, so they must agree closely.
  const Row rows[] = {{"random", -1, 8.90}, {"idle", 1, 11.96}, {"faster", 3, 7.19}, {"slower", 4, 21.01}};
  for (const Row& row : rows) {
    CAPTURE(row.name);
    double sum = 0;
    int crashes = 0;
    for (uint64_t seed = 0; seed < 200; ++seed) {
      const EpisodeStats s = run(env, seed, [&] { return row.action < 0 ? action_rng.integers(0, 5) : row.action; });
      CHECK(s.length <= 30);
      CHECK((s.crashed || s.length == 30));
      CHECK(s.ret <= 30.0);
      sum += s.ret;
      crashes += s.crashed;
    }
    CHECK(sum / 200 == Approx(row.mean).margin(0.005));
    if (row.action == 4) CHECK(crashes <= 10);
  }
}

TEST_CASE("highway-fast-v0: top-view rendering draws the ego in green at 30 % of the width", "[envs][highway][render]") {
  HighwayEnv env;
  env.reset(0);
  if (!mdqn::envs::highway::can_render()) {
    CHECK_THROWS_AS(mdqn::envs::highway::render_rgb(env), std::runtime_error);
    WARN("built without OpenCV: rendering not available");
    return;
  }
  const auto img = mdqn::envs::highway::render_rgb(env, 600, 150);
  REQUIRE(img.size() == 600u * 150u * 3u);
  const size_t centre = (75u * 600u + 180u) * 3u;  // the ego's centre pixel
  CHECK(img[centre] == 50);
  CHECK(img[centre + 1] == 200);
  CHECK(img[centre + 2] == 0);
  CHECK_THROWS_AS(mdqn::envs::highway::render_rgb(env, 0, 150), std::invalid_argument);
}
