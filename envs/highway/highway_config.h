#pragma once
// highway-fast-v0 configuration with highway-env's key names and defaults (highway-env 1.12.1,
// HighwayEnvFast.default_config merged over HighwayEnv and AbstractEnv).
#include <vector>

#include "envs/env.h"
#include "fields/field_visitor.h"

namespace mdqn::envs::highway {

/// Upstream config keys that change the dynamics or the reward. Rendering keys are not modelled.
struct HighwayConfig {
  int lanes_count = 3;              ///< lanes of the straight 10 km road (upstream base: 4)
  int vehicles_count = 20;          ///< traffic vehicles, the ego not included (base: 50)
  int initial_lane_id = -1;         ///< ego lane; -1 = upstream's None (drawn uniformly)
  double duration = 30.0;           ///< [s] of simulated time; truncated once time >= duration
  double ego_spacing = 1.5;         ///< spawn spacing factor of the ego (moves only its absolute x)
  double vehicles_density = 1.0;    ///< traffic spacing factor is 1 / density
  double simulation_frequency = 5;  ///< [Hz]; dt = 1 / simulation_frequency
  double policy_frequency = 1;      ///< [Hz]; frames per step = simulation_frequency // policy_frequency
  double collision_reward = -1.0;   ///< reward weights, as upstream
  double right_lane_reward = 0.1;
  double high_speed_reward = 0.4;
  double lane_change_reward = 0.0;  ///< accepted for compatibility; upstream never uses it (quirk Q7)
  std::vector<double> reward_speed_range = {20.0, 30.0};  ///< [m/s] forward speed mapped to [0, 1]
  bool normalize_reward = true;
  bool offroad_terminal = false;

  /// Frames per agent step, int(simulation_frequency // policy_frequency).
  int frames_per_step() const;

  /// The option list (`env.options`, upstream's names), with its cross-field rules: the reader
  /// and the docs table walk it.
  void visit(fields::FieldVisitor& v);
};

/// Reads upstream-named options over the defaults; every bad key or value is reported at once
/// through EnvOptionError ("vehicles_count: expected an integer in [0, 100], got '-3'").
HighwayConfig highway_config_from_options(const EnvOptions& options);

}  // namespace mdqn::envs::highway
