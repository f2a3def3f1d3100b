#pragma once
// One training run (`mdqn train`): actor loop, FSSR learner, evaluation, metrics, checkpoint/resume,
// summary.json. Reads in cleanrl's execution order; helpers live in learner/checkpoint/run_files.
#include <functional>
#include <string>

#include "core/agent_config.h"
#include "core/run_files.h"
#include "models/q_network.h"

namespace mdqn::core {

struct TrainOptions {
  bool resume = true;          ///< continue from <run>/checkpoint if present
  bool show_progress = true;   ///< single-line progress display
  /// Called after every finished episode (for tests and the sweep runner).
  std::function<void(const EpisodeRow&)> on_episode;
  /// Called before every update with the networks and the update count (fault-injection tests).
  std::function<void(models::QNetwork& online, models::QNetwork& target, int64_t update)> before_update;
  /// Called before every action with the step and the actor's sequence window (T * obs floats,
  /// oldest first), whatever picks the action (tests of the acting path).
  std::function<void(int64_t step, const std::vector<float>& window)> on_act;
};

/// Runs the experiment into `run_dir` (created; config.yaml, metrics.csv, train.log, checkpoint/,
/// and finally summary.json written atomically). Returns the summary. If summary.json already
/// exists the run is complete and is not repeated: its summary is read back instead.
RunSummary train(const ExperimentConfig& cfg, const std::string& run_dir, const TrainOptions& options = {});

/// Greedy evaluation: mean return of `episodes` episodes of the network's argmax policy on a fresh
/// env instance (seeds derived from `seed`, disjoint from training seeds).
double evaluate(const ExperimentConfig& cfg, models::QNetwork& net, int64_t episodes, uint64_t seed,
                const torch::Device& device);

/// Same with any policy of the sequence window (T * obs floats, oldest first) -> action.
double evaluate_policy(const ExperimentConfig& cfg, const std::function<int64_t(const std::vector<float>&)>& policy,
                       int64_t episodes, uint64_t seed);

/// Seed of episode `k` of a run with base seed `seed` (splitmix64 mixing; `stream` separates train/eval).
uint64_t episode_seed(uint64_t seed, uint64_t stream, uint64_t k);

}  // namespace mdqn::core
