#pragma once
// Checkpoints of a run: its networks, optimizer state, replay buffer, RNG states, counters and the
// episode in progress, written into <run>/checkpoint.new and swapped in by renames, so a kill at any
// moment leaves a complete checkpoint (the new one or the previous one).
//
// A run of a population writes its own checkpoint (its member's slice of the networks and
// optimizer), in the same format as a single run's. The population writes all members' new folders
// first and only then swaps them in (population_checkpoint.h), so the members always have a
// complete checkpoint of one common step.
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "core/flat_optimizer.h"
#include "models/q_network.h"
#include "replay/replay_buffer.h"

namespace mdqn::core {

/// Counters and accumulators of the trainer that a resume must restore exactly.
struct TrainerState {
  int64_t step = 0;              ///< env steps done
  int64_t episode = 0;           ///< episodes finished
  int64_t updates = 0;
  double smoothed_return = 0, smoothed_td = 0;
  bool have_smoothed_return = false, have_smoothed_td = false;
  double td_sum = 0;             ///< TD losses since the last finished episode
  int64_t td_count = 0;
  double summary_return_sum = 0, summary_td_sum = 0;  ///< over episodes counted in the summary
  int64_t summary_episodes = 0, summary_td_episodes = 0;
  double last_eval_return = std::numeric_limits<double>::quiet_NaN();
  double wall_seconds = 0;       ///< wall time of earlier sessions of this run
  std::mt19937_64 rng;           ///< actor RNG (epsilon-greedy, random actions)
  /// The episode in progress: its actions so far and their return. A resume replays the actions
  /// from the episode's reset seed, which brings the env back to where it was (every env here is
  /// deterministic under reset(seed) and a fixed action sequence).
  std::vector<int64_t> episode_actions;
  double episode_return = 0;
};

/// One run's parts that a checkpoint holds besides its TrainerState. `member` picks the run's slice
/// of population networks and optimizer (0 for a single run).
struct CheckpointParts {
  models::QNetwork online, target;
  FlatAdam* optimizer = nullptr;
  int64_t member = 0;
  replay::ReplayBuffer* replay = nullptr;
  /// The actor's window at the checkpoint (T * obs floats), compared after the episode's replay.
  std::vector<float>* window = nullptr;
};

/// Writes <run>/checkpoint.new completely (state.txt last). Any failure (a full disk, say) removes
/// checkpoint.new and throws std::runtime_error naming the file and the reason; the checkpoint in
/// place is never touched.
void write_checkpoint(const std::string& run_dir, const TrainerState& state, const CheckpointParts& parts);
/// Makes checkpoint.new the checkpoint; the previous one becomes checkpoint.old.
void commit_checkpoint(const std::string& run_dir);
/// Removes checkpoint.old (once every member of a population has committed).
void drop_old_checkpoint(const std::string& run_dir);

/// A complete checkpoint folder of a run and its step.
struct CheckpointFolder {
  std::string path;
  int64_t step = 0;
};
/// The run's complete checkpoint folders (checkpoint, checkpoint.new, checkpoint.old: those with a
/// readable state.txt), newest step first. A corrupt state.txt throws std::runtime_error naming it.
std::vector<CheckpointFolder> checkpoint_folders(const std::string& run_dir);

/// Restores a checkpoint folder into `state` and `parts` (the member's slice). With
/// `restore_torch_rng`, also LibTorch's global CPU generator (dropout draws). A truncated or corrupt
/// file throws std::runtime_error naming it.
void read_checkpoint(const std::string& folder, TrainerState& state, const CheckpointParts& parts,
                     bool restore_torch_rng);

/// Removes checkpoint/, checkpoint.new/ and checkpoint.old/ of a complete run (also what a kill
/// between summary.json and the cleanup left behind).
void remove_checkpoints(const std::string& run_dir);

}  // namespace mdqn::core
