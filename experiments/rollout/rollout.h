#pragma once
// `mdqn rollout`: run a scripted policy for N episodes of a registered env (episode k resets
// with seed + k) and summarise returns and lengths.
#include <cstdint>
#include <string>
#include <vector>

#include "core/episode_loop.h"
#include "envs/env.h"

namespace mdqn::experiments {

struct RolloutOptions {
  std::string env_id;              ///< any id of envs::registered_ids()
  envs::EnvOptions env_options;    ///< upstream-named env options
  std::string policy = "random";   ///< random | noop | constant:K | heuristic (see make_policy)
  int64_t episodes = 10;           ///< >= 1
  uint64_t seed = 0;               ///< episode k resets with seed + k; the random policy uses seed
};

/// One finished episode (episode k of a run resets with seed + k).
using EpisodeRecord = core::EpisodeRecord;

/// Mean, sample std (n-1; 0 for n = 1), min and max.
struct SeriesStats {
  double mean = 0.0, std = 0.0, min = 0.0, max = 0.0;
};
SeriesStats series_stats(const std::vector<double>& values);

struct RolloutResult {
  std::vector<EpisodeRecord> episodes;
  SeriesStats returns;
  SeriesStats lengths;
  double seconds = 0.0;  ///< wall time of the episodes, policy included
};

/// Runs the rollout. Bad options throw std::invalid_argument (EnvOptionError for env options).
RolloutResult run_rollout(const RolloutOptions& options);

/// Writes `episode,seed,return,length,terminated,truncated` rows; throws std::runtime_error on IO failure.
void write_rollout_csv(const std::string& path, const RolloutResult& result);

/// The human-readable summary printed by `mdqn rollout`.
std::string format_rollout(const RolloutOptions& options, const RolloutResult& result);

}  // namespace mdqn::experiments
