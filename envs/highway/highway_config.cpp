#include "envs/highway/highway_config.h"

#include <cmath>

#include "envs/option_layer.h"

namespace mdqn::envs::highway {

int HighwayConfig::frames_per_step() const {
  return static_cast<int>(std::floor(simulation_frequency / policy_frequency));
}

HighwayConfig highway_config_from_options(const EnvOptions& options) {
  HighwayConfig c;
  const std::string id = "highway-fast-v0";
  config::ConfigReader r({options_layer(id, options, {"reward_speed_range"})});
  r.read("lanes_count", c.lanes_count, config::int_range(1, 10));
  // Bounds keep every vehicle short of the 10 km lane end, whose routing we do not model.
  r.read("vehicles_count", c.vehicles_count, config::int_range(0, 100));
  r.read("initial_lane_id", c.initial_lane_id, config::int_range(-1, 9));
  r.read("duration", c.duration, config::in_range(1.0, 150.0));
  r.read("ego_spacing", c.ego_spacing, config::in_range(0.1, 10.0));
  r.read("vehicles_density", c.vehicles_density, config::in_range(0.1, 10.0));
  r.read("simulation_frequency", c.simulation_frequency, config::in_range(1.0, 100.0));
  r.read("policy_frequency", c.policy_frequency, config::in_range(0.1, 100.0));
  r.read("collision_reward", c.collision_reward, config::in_range(-100.0, 100.0));
  r.read("right_lane_reward", c.right_lane_reward, config::in_range(-100.0, 100.0));
  r.read("high_speed_reward", c.high_speed_reward, config::in_range(-100.0, 100.0));
  r.read("lane_change_reward", c.lane_change_reward, config::in_range(-100.0, 100.0));
  r.read("reward_speed_range", c.reward_speed_range);
  r.read("normalize_reward", c.normalize_reward);
  r.read("offroad_terminal", c.offroad_terminal);
  // Cross-field rules, reported with the reader's issues.
  if (c.initial_lane_id >= c.lanes_count)
    r.add_issue("initial_lane_id", "expected -1 (random) or a lane in [0, " + std::to_string(c.lanes_count - 1) +
                                       "], got " + std::to_string(c.initial_lane_id));
  if (c.reward_speed_range.size() != 2 || !(c.reward_speed_range[0] < c.reward_speed_range[1]))
    r.add_issue("reward_speed_range", "expected two numbers [low, high] with low < high");
  if (c.frames_per_step() < 1)
    r.add_issue("policy_frequency", "expected policy_frequency <= simulation_frequency");
  if (c.normalize_reward && !(c.collision_reward < c.high_speed_reward + c.right_lane_reward))
    r.add_issue("collision_reward", "expected collision_reward < high_speed_reward + right_lane_reward "
                                    "when normalize_reward is true");
  finish_options(id, options, r);
  return c;
}

}  // namespace mdqn::envs::highway
