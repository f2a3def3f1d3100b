#pragma once
// Gymnasium 1.4 CartPole-v1 (gymnasium/envs/classic_control/cartpole.py, TimeLimit(500) of the
// registered id included), bit for bit: the same reset draw from numpy's Generator, the same float64
// Euler physics, thresholds, rewards and flags, and float32 observations of the float64 state.
// Plus `masked_velocity`: the memory variant that shows only cart position and pole angle.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "envs/env.h"
#include "envs/numpy_rng/numpy_rng.h"
#include "fields/field_visitor.h"

namespace mdqn::envs {

namespace cartpole {
// Upstream's constants, written as upstream computes them (the derived ones in the same order).
constexpr double kGravity = 9.8;
constexpr double kMassCart = 1.0;
constexpr double kMassPole = 0.1;
constexpr double kTotalMass = kMassPole + kMassCart;
constexpr double kLength = 0.5;  ///< half the pole's length
constexpr double kPoleMassLength = kMassPole * kLength;
constexpr double kForceMag = 10.0;
constexpr double kTau = 0.02;  ///< seconds per step (Euler integrator)
constexpr double kPi = 3.141592653589793;  ///< math.pi
constexpr double kThetaThresholdRadians = 12 * 2 * kPi / 360;  ///< 12 degrees
constexpr double kXThreshold = 2.4;
}  // namespace cartpole

/// Upstream's kwarg and reset options plus the TimeLimit and the masked variant (same names
/// where upstream has them).
struct CartPoleOptions {
  bool masked_velocity = false;      ///< observation {x, theta} (shape {2}) instead of the 4 state values
  bool sutton_barto_reward = false;  ///< upstream kwarg: 0 per step, -1 on (and after) termination
  int64_t max_episode_steps = 500;   ///< TimeLimit: truncated on this agent step after reset
  double reset_low = -0.05;          ///< upstream's reset(options={"low": ...})
  double reset_high = 0.05;          ///< upstream's reset(options={"high": ...}); must be >= reset_low

  /// The option list (`env.options`): the reader, the constructor check and the docs table walk it.
  void visit(fields::FieldVisitor& v);
};

/// Reads `masked_velocity`, `sutton_barto_reward`, `max_episode_steps`, `reset_low`, `reset_high`;
/// unknown keys or bad values throw EnvOptionError naming each.
CartPoleOptions parse_cartpole_options(const EnvOptions& options);

/// State and observation order: cart position x (m), cart velocity, pole angle theta (rad, 0 =
/// upright, positive = leaning right), pole angular velocity. Actions: 0 push left, 1 push right.
class CartPole : public Env {
 public:
  explicit CartPole(CartPoleOptions options = {});

  std::string id() const override { return "CartPole-v1"; }
  std::vector<int64_t> observation_shape() const override;  ///< {4}, or {2} when masked
  int64_t num_actions() const override { return 2; }
  std::vector<std::string> action_names() const override;  ///< push_left, push_right
  /// `reset(seed=seed)`: np_random = default_rng(seed), state = uniform(reset_low, reset_high, 4).
  std::vector<float> reset(uint64_t seed) override;
  /// `reset()` without a seed: continues the generator (seeded from OS entropy if never seeded).
  std::vector<float> reset_unseeded();
  /// One Euler step of 0.02 s. Throws std::invalid_argument for an action outside [0, 1] and
  /// std::logic_error before the first reset. Stepping on after termination does what upstream
  /// does (without its warning): the physics keeps integrating, `terminated` is recomputed from the
  /// state, and the reward is 0 (-1 with sutton_barto_reward); the step counter keeps counting.
  StepResult step(int64_t action) override;

  /// A top view in upstream's layout (600 x 400, white, black cart and track, brown pole, blue
  /// axle), drawn without antialiasing; needs no OpenCV.
  bool has_rgb_render() const override { return true; }
  RgbImage render_rgb_image() const override;
  /// A linear balancing controller on the full float64 state (also under masked_velocity, where
  /// it sees what the observation hides): push right when x + 1.6 x' + 18 theta + 3 theta' > 0.
  /// It holds every seed tried for the 500 steps.
  bool has_heuristic() const override { return true; }
  int64_t heuristic_action(const std::vector<float>& observation) const override;

  // Introspection for tests and parity tools (not part of the Env contract).
  /// The float64 state (upstream's env.unwrapped.state).
  const std::array<double, 4>& state() const { return state_; }
  /// Agent steps since the last reset.
  int64_t elapsed_steps() const { return elapsed_steps_; }
  const CartPoleOptions& options() const { return options_; }

 private:
  std::vector<float> start_episode();
  std::vector<float> observe() const;

  CartPoleOptions options_;
  std::optional<NumpyRng> rng_;
  std::array<double, 4> state_{};
  bool has_state_ = false;
  std::optional<int64_t> steps_beyond_terminated_;
  int64_t elapsed_steps_ = 0;
};

}  // namespace mdqn::envs
