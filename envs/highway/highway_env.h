#pragma once
// highway-fast-v0 (highway-env 1.12.1, HighwayEnvFast): reset/spawn, the 5-frame agent step,
// KinematicObservation (5 x 5), the normalised reward and termination.
#include <cstdint>
#include <string>
#include <vector>

#include "envs/env.h"
#include "envs/highway/highway_config.h"
#include "envs/highway/highway_road.h"
#include "envs/numpy_rng/numpy_rng.h"

namespace mdqn::envs::highway {

/// The reward terms of the last step (upstream's info["rewards"]).
struct RewardTerms {
  double collision = 0;   ///< 1 if the ego crashed
  double right_lane = 0;  ///< target lane id / (lanes_count - 1)
  double high_speed = 0;  ///< forward speed mapped from reward_speed_range to [0, 1], clipped
  double on_road = 0;     ///< 1 while the ego is on its lane (margin 0)
};

class HighwayEnv final : public Env {
 public:
  explicit HighwayEnv(HighwayConfig config = {});

  std::string id() const override { return "highway-fast-v0"; }
  std::vector<int64_t> observation_shape() const override { return {5, 5}; }
  int64_t num_actions() const override { return 5; }
  /// LANE_LEFT, IDLE, LANE_RIGHT, FASTER, SLOWER (LANE_RIGHT is +1 lane id, +4 m in y).
  std::vector<std::string> action_names() const override;
  /// Seeds the generator as `np.random.default_rng(seed)` and builds the scene: the same seed gives
  /// upstream's `reset(seed=seed)` scene.
  std::vector<float> reset(uint64_t seed) override;
  /// Builds a new scene from the generator's current stream (upstream's `reset()` without a seed).
  std::vector<float> reset_unseeded();
  StepResult step(int64_t action) override;
  /// The top view of highway_render.h at its defaults (600 x 150); needs OpenCV in the build.
  bool has_rgb_render() const override;
  RgbImage render_rgb_image() const override;

  const HighwayConfig& config() const { return config_; }
  /// The vehicles, ego first, in upstream's road-list order.
  const std::vector<Vehicle>& vehicles() const { return road_.vehicles(); }
  double time() const { return time_; }
  const RewardTerms& reward_terms() const { return terms_; }

 private:
  void build_scene();
  std::vector<float> observe() const;
  double reward();

  HighwayConfig config_;
  NumpyRng rng_;
  Road road_;
  double time_ = 0;
  int64_t frames_ = 0;  ///< simulation frames since reset (upstream's `steps`)
  RewardTerms terms_;
  bool has_scene_ = false;
};

}  // namespace mdqn::envs::highway
