#include "envs/highway/highway_config.h"

#include <cmath>

#include "envs/option_layer.h"

namespace mdqn::envs::highway {

int HighwayConfig::frames_per_step() const {
  return static_cast<int>(std::floor(simulation_frequency / policy_frequency));
}

void HighwayConfig::visit(fields::FieldVisitor& v) {
  using namespace fields;
  v.field("lanes_count", lanes_count, int_range(1, 10), "lanes of the straight 10 km road");
  // Bounds keep every vehicle short of the 10 km lane end, whose routing we do not model.
  v.field("vehicles_count", vehicles_count, int_range(0, 100), "traffic vehicles, the ego not included");
  v.field("initial_lane_id", initial_lane_id, int_range(-1, 9), "ego lane; -1 = drawn uniformly (upstream's None)");
  v.field("duration", duration, in_range(1.0, 150.0), "s of simulated time; truncated once time >= duration");
  v.field("ego_spacing", ego_spacing, in_range(0.1, 10.0), "spawn spacing factor of the ego");
  v.field("vehicles_density", vehicles_density, in_range(0.1, 10.0), "traffic spacing factor is 1 / density");
  v.field("simulation_frequency", simulation_frequency, in_range(1.0, 100.0), "Hz; dt = 1 / simulation_frequency");
  v.field("policy_frequency", policy_frequency, in_range(0.1, 100.0),
          "Hz; frames per step = simulation_frequency // policy_frequency");
  v.field("collision_reward", collision_reward, in_range(-100.0, 100.0), "reward weight of a crash");
  v.field("right_lane_reward", right_lane_reward, in_range(-100.0, 100.0), "reward weight of the lane index");
  v.field("high_speed_reward", high_speed_reward, in_range(-100.0, 100.0), "reward weight of the scaled speed");
  v.field("lane_change_reward", lane_change_reward, in_range(-100.0, 100.0),
          "accepted for compatibility; upstream never uses it");
  v.list("reward_speed_range", reward_speed_range, in_range(-1e6, 1e6),
         "m/s, [low, high]: forward speed mapped to [0, 1]; also written `20,30`");
  v.field("normalize_reward", normalize_reward, "map the reward to [0, 1]");
  v.field("offroad_terminal", offroad_terminal, "terminate when the ego leaves the road");
  v.rule("initial_lane_id", initial_lane_id < lanes_count ? std::string()
                                                          : "expected -1 (random) or a lane in [0, " +
                                                                std::to_string(lanes_count - 1) + "], got " +
                                                                std::to_string(initial_lane_id));
  v.rule("reward_speed_range", reward_speed_range.size() == 2 && reward_speed_range[0] < reward_speed_range[1]
                                   ? std::string()
                                   : "expected two numbers [low, high] with low < high");
  v.rule("policy_frequency", frames_per_step() >= 1 ? std::string()
                                                    : "expected policy_frequency <= simulation_frequency");
  v.rule("collision_reward", !normalize_reward || collision_reward < high_speed_reward + right_lane_reward
                                 ? std::string()
                                 : "expected collision_reward < high_speed_reward + right_lane_reward when "
                                   "normalize_reward is true");
}

HighwayConfig highway_config_from_options(const EnvOptions& options) {
  HighwayConfig c;
  read_options("highway-fast-v0", options, c, {"reward_speed_range"});
  return c;
}

}  // namespace mdqn::envs::highway
