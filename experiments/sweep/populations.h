#pragma once
// Grouping a sweep's runs into populations: compatible runs (core/population_config.h) that can
// resume together train in lockstep in one `mdqn train` process (docs/population.md).
#include <cstdint>
#include <string>
#include <vector>

#include "experiments/sweep/sweep_plan.h"

namespace mdqn::experiments {

/// Parses the --population flag: "auto", "1" (every run its own process) or N >= 1 (at most N runs
/// per population). Returns the largest population size; auto gives 0 (no limit). Throws
/// std::invalid_argument naming the flag otherwise.
int64_t parse_population_flag(const std::string& flag);

/// Groups the plan's runs (indices in `todo`, plan order kept) into populations of at most
/// `max_size` runs (0: no limit): runs with equal core::population_key and the same newest
/// checkpoint step (none counts as a step of its own) share a population. max_size 1 gives one run
/// per group.
std::vector<std::vector<size_t>> group_populations(const SweepPlan& plan, const std::vector<size_t>& todo,
                                                   int64_t max_size);

}  // namespace mdqn::experiments
