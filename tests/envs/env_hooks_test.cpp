// The optional Env hooks (RGB render, heuristic controller): defaults, and each env's overrides
// against the functions they wrap.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include "envs/highway/highway_env.h"
#include "envs/highway/highway_render.h"
#include "envs/lunar_lander/lunar_heuristic.h"
#include "envs/lunar_lander/lunar_lander.h"
#include "envs/lunar_lander/lunar_render.h"
#include "envs/registry.h"
#ifdef MDQN_HAVE_ALE
#include "envs/atari/atari_env.h"
#endif

namespace {
// An env that overrides no hook.
class PlainEnv : public mdqn::envs::Env {
 public:
  std::string id() const override { return "Plain-v0"; }
  std::vector<int64_t> observation_shape() const override { return {1}; }
  int64_t num_actions() const override { return 1; }
  std::vector<float> reset(uint64_t) override { return {0.0f}; }
  mdqn::envs::StepResult step(int64_t) override { return {{0.0f}, 0.0, true, false}; }
};
}  // namespace

TEST_CASE("Env hooks: the defaults say not supported and name the env", "[envs][hooks]") {
  PlainEnv env;
  env.reset(0);
  CHECK_FALSE(env.has_rgb_render());
  CHECK_FALSE(env.has_heuristic());
  CHECK_THROWS_AS(env.render_rgb_image(), std::logic_error);
  CHECK_THROWS_WITH(env.render_rgb_image(), Catch::Contains("Plain-v0 has no RGB render"));
  CHECK_THROWS_WITH(env.heuristic_action({0.0f}), Catch::Contains("Plain-v0 provides no heuristic"));
}

TEST_CASE("Env hooks: LunarLander-v3's heuristic is upstream's controller on the observation", "[envs][hooks][lunar]") {
  mdqn::envs::LunarLander env;
  const mdqn::envs::Env& base = env;
  REQUIRE(base.has_heuristic());
  std::vector<float> obs = env.reset(3);
  for (int k = 0; k < 100; ++k) {
    const int64_t a = base.heuristic_action(obs);
    CHECK(a == mdqn::envs::lunar::heuristic_action(obs));
    const auto r = env.step(a);
    if (r.terminated || r.truncated) break;
    obs = r.observation;
  }
}

TEST_CASE("Env hooks: the renders of highway and LunarLander are their render_rgb at the default size",
          "[envs][hooks][render]") {
  mdqn::envs::highway::HighwayEnv hw;
  CHECK_FALSE(hw.has_heuristic());
  CHECK(hw.has_rgb_render() == mdqn::envs::highway::can_render());
  mdqn::envs::LunarLander lunar;
  CHECK(lunar.has_rgb_render() == mdqn::envs::lunar::can_render());
  if (!hw.has_rgb_render() || !lunar.has_rgb_render()) {
    WARN("built without OpenCV: the render comparison is skipped");
    return;
  }
  hw.reset(1);
  const auto a = hw.render_rgb_image();
  CHECK(a.width == 600);
  CHECK(a.height == 150);
  CHECK(a.pixels == mdqn::envs::highway::render_rgb(hw));
  lunar.reset(1);
  const auto b = lunar.render_rgb_image();
  CHECK(b.width == 600);
  CHECK(b.height == 400);
  CHECK(b.pixels == mdqn::envs::lunar::render_rgb(lunar));
}

#ifdef MDQN_HAVE_ALE
TEST_CASE("Env hooks: an Atari env renders its RGB screen", "[envs][hooks][atari]") {
  mdqn::envs::AtariEnv env(mdqn::envs::parse_atari_options("ALE/Pong-v5", {}));
  REQUIRE(env.has_rgb_render());
  CHECK_FALSE(env.has_heuristic());
  env.reset(0);
  const auto image = env.render_rgb_image();
  CHECK(image.width == 160);
  CHECK(image.height == 210);
  CHECK(image.pixels == env.render_rgb());
}
#endif

TEST_CASE("Env hooks: every registered env answers them consistently", "[envs][hooks]") {
  for (const std::string& id : mdqn::envs::registered_ids()) {
    INFO(id);
    auto env = mdqn::envs::make(id);
    std::vector<float> obs = env->reset(0);
    if (env->has_rgb_render()) {
      const auto image = env->render_rgb_image();
      CHECK(image.width > 0);
      CHECK(image.height > 0);
      CHECK(image.pixels.size() == static_cast<size_t>(image.width) * image.height * 3);
    } else {
      CHECK_THROWS(env->render_rgb_image());
    }
    if (env->has_heuristic()) {
      const int64_t a = env->heuristic_action(obs);
      CHECK(a >= 0);
      CHECK(a < env->num_actions());
    } else {
      CHECK_THROWS_AS(env->heuristic_action(obs), std::logic_error);
    }
  }
}
