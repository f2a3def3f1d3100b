#pragma once
// Grouping a sweep's runs into populations: compatible runs (core/population_config.h) that can
// resume together train in lockstep in one `mdqn train` process (docs/population.md).
#include <cstdint>
#include <string>
#include <vector>

#include "core/experiment_config.h"
#include "experiments/sweep/sweep_plan.h"

namespace mdqn::experiments {

/// The --population value "auto": the size limit depends on each run's config
/// (auto_population_limit).
inline constexpr int64_t kAutoPopulation = -1;

/// Parses the --population flag: "auto" (kAutoPopulation), "1" (every run its own process) or
/// N >= 1 (at most N runs per population). Throws std::invalid_argument naming the flag otherwise.
int64_t parse_population_flag(const std::string& flag);

/// The largest population of a run's group under --population auto, whichever measured faster in
/// `mdqn bench population` (docs/performance.md, "Population training"): on CUDA no limit (0); on
/// the CPU no limit for plain DQN and the baselines, and 1 (their own processes) for the sequence
/// encoders, whose populations trained no faster than separate processes on 2 cores.
int64_t auto_population_limit(const core::ExperimentConfig& cfg);

/// Groups the plan's runs (indices in `todo`, plan order kept) into populations of at most
/// `max_size` runs (0: no limit; kAutoPopulation: auto_population_limit of the group's runs): runs with equal core::population_key and the same newest
/// checkpoint step (none counts as a step of its own) share a population. max_size 1 gives one run
/// per group.
std::vector<std::vector<size_t>> group_populations(const SweepPlan& plan, const std::vector<size_t>& todo,
                                                   int64_t max_size);

}  // namespace mdqn::experiments
