#pragma once
// Gymnasium LunarLander-v3 (discrete) on Box2D 2.4.1: a port of gymnasium/envs/box2d/lunar_lander.py
// v1.4.0 with default kwargs, TimeLimit(1000) included.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "envs/env.h"
#include "envs/lunar_lander/lunar_world.h"
#include "envs/numpy_rng/numpy_rng.h"
#include "fields/field_visitor.h"

namespace mdqn::envs {

/// Upstream kwargs (same names); only the discrete variant is built.
struct LunarLanderOptions {
  double gravity = -10.0;          ///< m/s^2, must satisfy -12 < gravity < 0 (upstream asserts)
  bool enable_wind = false;        ///< wind force and turbulence torque while no leg touches
  double wind_power = 15.0;        ///< N, upstream recommends [0, 20]
  double turbulence_power = 1.5;   ///< N*m, upstream recommends [0, 2]
  int64_t max_episode_steps = 1000;  ///< TimeLimit: truncated on this agent step after reset

  /// The option list (`env.options`): the reader, the constructor check and the docs table walk it.
  void visit(fields::FieldVisitor& v);
};

/// Reads `gravity`, `enable_wind`, `wind_power`, `turbulence_power`, `max_episode_steps`;
/// unknown keys or bad values throw EnvOptionError.
LunarLanderOptions parse_lunar_lander_options(const EnvOptions& options);

/// Observation (8 floats, upstream units, not clipped): x, y, vx, vy, angle (unwrapped), 0.4*omega,
/// leg[0] contact, leg[1] contact. Actions: 0 noop, 1 left engine, 2 main engine, 3 right engine.
class LunarLander : public Env {
 public:
  explicit LunarLander(LunarLanderOptions options = {});

  std::string id() const override { return "LunarLander-v3"; }
  std::vector<int64_t> observation_shape() const override { return {8}; }
  int64_t num_actions() const override { return 4; }
  std::vector<std::string> action_names() const override;
  /// `reset(seed=seed)`: a new generator from the seed, a new world, and one no-op physics step
  /// whose observation is returned (it does not count toward max_episode_steps).
  std::vector<float> reset(uint64_t seed) override;
  /// `reset()` without a seed: continues the generator (seeded from OS entropy if never seeded).
  std::vector<float> reset_unseeded();
  /// One agent step. Throws std::invalid_argument for an action outside [0, 3] and
  /// std::logic_error before the first reset. Stepping after termination repeats upstream's
  /// latched outcome.
  StepResult step(int64_t action) override;
  /// The scene of lunar_render.h (600 x 400); needs OpenCV in the build.
  bool has_rgb_render() const override;
  RgbImage render_rgb_image() const override;
  /// Upstream's `heuristic` controller (lunar_heuristic.h) on the observation.
  bool has_heuristic() const override { return true; }
  int64_t heuristic_action(const std::vector<float>& observation) const override;

  // Introspection for tests, rendering and parity tools (not part of the Env contract).
  /// The observation before narrowing to float, as used for shaping.
  const std::array<double, 8>& state() const { return state_; }
  /// Shaping of the current state (upstream's reward shaping); the previous step's value after a step.
  double shaping() const { return prev_shaping_.value_or(0.0); }
  /// Agent steps since the last reset.
  int64_t elapsed_steps() const { return elapsed_steps_; }
  const lunar::Terrain& terrain() const { return terrain_; }
  /// The episode's world; null before the first reset. Tests may move bodies through it.
  lunar::LunarWorld* world() { return world_.get(); }
  /// The episode's generator (the one upstream calls self.np_random); throws before a seed.
  NumpyRng& rng();
  const LunarLanderOptions& options() const { return options_; }

 private:
  std::vector<float> start_episode();
  /// Upstream's LunarLander.step without the TimeLimit wrapper.
  StepResult physics_step(int action);

  LunarLanderOptions options_;
  std::optional<NumpyRng> rng_;
  std::unique_ptr<lunar::LunarWorld> world_;
  lunar::Terrain terrain_;
  std::array<double, 8> state_{};
  std::optional<double> prev_shaping_;
  int64_t elapsed_steps_ = 0;
  int64_t wind_idx_ = 0;
  int64_t torque_idx_ = 0;
};

}  // namespace mdqn::envs
