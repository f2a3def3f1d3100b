#pragma once
// The scripted controller of Gymnasium's lunar_lander.py (`heuristic`), discrete variant: upstream's
// demo and unit-test policy. Mean return ~240 on LunarLander-v3.
#include <cstdint>
#include <vector>

namespace mdqn::envs::lunar {

/// Action (0..3) for the 8-float LunarLander observation `s`, computed in double.
/// Throws std::invalid_argument if `s` does not hold 8 values.
int64_t heuristic_action(const std::vector<float>& s);

}  // namespace mdqn::envs::lunar
