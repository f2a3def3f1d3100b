#pragma once
// Which runs can train together as one population: the same experiment in everything but the seed,
// the gradient clip and the replay sampler (and their names and variant labels). Env, model, replay
// storage, step budget, schedules and device must agree, since the members step in lockstep through
// one network of stacked parameters and one optimizer.
#include <string>
#include <vector>

#include "core/agent_config.h"

namespace mdqn::core {

/// The config with the fields a population's members may differ in set to fixed values, as YAML:
/// two runs can share a population exactly when their keys are equal.
std::string population_key(const ExperimentConfig& cfg);

/// Throws std::invalid_argument naming the first config key (section.key: value vs value) in which a
/// run differs from the first beyond the fields a population allows, and the two runs' names.
void check_population_compatible(const std::vector<ExperimentConfig>& configs);

}  // namespace mdqn::core
