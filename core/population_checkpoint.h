#pragma once
// Checkpoints of a whole population: every member keeps its own checkpoint folder (checkpoint.h), and
// the members always share one complete checkpoint step, so a kill at any moment resumes the whole
// population in lockstep.
#include <cstdint>
#include <string>
#include <vector>

#include "core/checkpoint.h"

namespace mdqn::core {

/// Writes every member's checkpoint.new, then swaps them all in, then drops the old ones. A kill
/// between any two of these leaves each member both the previous and the new checkpoint or, once the
/// first swap happened, the new one in place or in checkpoint.new: common_checkpoint finds the newest
/// step they all have. A write failure (full disk) throws before anything is swapped.
void save_population_checkpoint(const std::vector<std::string>& run_dirs, const std::vector<const TrainerState*>& states,
                                const std::vector<CheckpointParts>& parts);

/// The newest step of which every run has a complete checkpoint, and each run's folder of it. Empty
/// when no run has a checkpoint. Throws std::invalid_argument naming the runs when some have a
/// checkpoint and others none, or they share no step (they cannot resume in lockstep; `mdqn sweep`
/// groups runs by their checkpoint step, so this only happens when runs are put together by hand).
std::vector<std::string> common_checkpoint(const std::vector<std::string>& run_dirs, int64_t* step);

}  // namespace mdqn::core
