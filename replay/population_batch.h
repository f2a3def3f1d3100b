#pragma once
// Population batches: each member's replay buffer samples its own rows (its own sampler, generator
// and priorities) into its slice of one (P, B, ...) host batch, members in parallel, and the batch
// reaches the device in one copy per block.
#include <cstdint>
#include <vector>

#include <torch/torch.h>

#include "replay/batch_blocks.h"
#include "replay/replay_buffer.h"

namespace mdqn::replay {

class PopulationBatcher {
 public:
  /// Member m's rows are buffers[m]->sample(batch_size, beta) exactly; indices are member-major
  /// (member m's at [m * B, (m + 1) * B)). All buffers must share obs shape, dtype and T, and hold at
  /// least batch_size sampleable transitions (else std::invalid_argument naming the member).
  Batch sample(const std::vector<ReplayBuffer*>& buffers, int64_t batch_size, double beta, const torch::Device& device);
  size_t bytes() const { return blocks_.bytes(); }

 private:
  BatchBlocks blocks_;
};

}  // namespace mdqn::replay
