#pragma once
// Checkpoints of a run: networks, optimizer, replay buffer, RNG states and counters, written into
// <run>/checkpoint.new and swapped in by renames, so a kill at any moment leaves a complete
// checkpoint (the new one or the previous one).
#include <cstdint>
#include <random>
#include <string>

#include <torch/torch.h>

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
};

void save_checkpoint(const std::string& run_dir, const TrainerState& state, models::QNetwork& online,
                     models::QNetwork& target, torch::optim::Optimizer& optimizer, const replay::ReplayBuffer& replay);

/// Removes checkpoint/, checkpoint.new/ and checkpoint.old/ of a complete run (also what a kill
/// between summary.json and the cleanup left behind).
void remove_checkpoints(const std::string& run_dir);

/// Restores a checkpoint if one exists; returns false when there is none.
bool load_checkpoint(const std::string& run_dir, TrainerState& state, models::QNetwork& online,
                     models::QNetwork& target, torch::optim::Optimizer& optimizer, replay::ReplayBuffer& replay);

}  // namespace mdqn::core
