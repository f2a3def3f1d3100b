#pragma once
// Training runs (`mdqn train`): actor loop, FSSR learner, evaluation, metrics, checkpoint/resume,
// summary.json. A population trains several runs of one sweep in lockstep in one process
// (docs/population.md); a single run is a population of one, through the same code. Reads in
// cleanrl's execution order; helpers live in learner/checkpoint/run_files.
#include <functional>
#include <string>
#include <vector>

#include "core/agent_config.h"
#include "core/evaluation.h"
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

/// One run of a population: its resolved config and its run directory.
struct PopulationRun {
  ExperimentConfig config;
  std::string dir;
};

/// Wall seconds of each phase of the population's steps (benchmarks), summed from `from_step` on.
struct PhaseSeconds {
  int64_t from_step = 0;
  double act = 0;         ///< epsilon draws and the batched greedy forward
  double env = 0;         ///< the envs' steps, replay adds, windows (members in parallel)
  double sample = 0;      ///< population batch sampled and sent to the device
  double update = 0;      ///< forward, backward, clip, optimizer step, the host's copy of the numbers
  double priorities = 0;  ///< priority updates and per-member update bookkeeping
  double rest = 0;        ///< target syncs, episode ends, evaluation, checkpoints, progress
  int64_t steps = 0;      ///< steps counted
};

/// The hooks of TrainOptions with the member index (the run's position in the population).
struct PopulationOptions {
  bool resume = true;
  bool show_progress = true;
  std::function<void(int64_t member, const EpisodeRow&)> on_episode;
  /// The population networks (every member on the leading axis of each parameter).
  std::function<void(models::QNetwork& online, models::QNetwork& target, int64_t update)> before_update;
  std::function<void(int64_t member, int64_t step, const std::vector<float>& window)> on_act;
  /// Called after every env step of the population with the step count (benchmarks time with it).
  std::function<void(int64_t step)> on_step;
  /// When set, filled with the time each phase of the steps took (mdqn bench population).
  PhaseSeconds* phases = nullptr;
};

/// What became of one run of a population.
struct PopulationResult {
  RunSummary summary;       ///< when it finished (or had finished before: `skipped`)
  bool finished = false;
  bool skipped = false;     ///< summary.json existed: the run was complete and not repeated
  std::string error;        ///< why it stopped early (a non-finite update); empty otherwise
};

/// Trains the runs as one population (their configs must be compatible: core/population_config.h)
/// into their run directories, exactly as each would be written by a single `mdqn train`:
/// config.yaml, metrics.csv, train.log, checkpoint/ while running, then model.pt and summary.json
/// (written atomically). Runs whose summary.json exists are complete and skipped; interrupted ones
/// resume from their common checkpoint. A run that hits a non-finite update stops alone, with the
/// reason in its train.log and its result; the others go on. Other errors (bad config, unreadable
/// checkpoint, full disk) throw.
std::vector<PopulationResult> train_population(const std::vector<PopulationRun>& runs,
                                               const PopulationOptions& options = {});

/// Runs the experiment into `run_dir`: a population of one. Returns the summary. If summary.json
/// already exists the run is complete and is not repeated (the returned summary has only env set).
/// A non-finite update throws std::runtime_error naming the quantity, the step and the update.
RunSummary train(const ExperimentConfig& cfg, const std::string& run_dir, const TrainOptions& options = {});

}  // namespace mdqn::core
