#pragma once
// Population batches: each member's replay buffer samples its own rows (its own sampler, generator
// and priorities) into its slice of one (P, B, ...) host batch, members in parallel, and the batch
// reaches the device in one copy per block.
#include <cstdint>
#include <functional>
#include <vector>

#include <torch/torch.h>

#include "replay/batch_blocks.h"
#include "replay/replay_buffer.h"

namespace mdqn::replay {

/// Runs f(i) for every i in [0, n), in any order or concurrently, and returns when all are done (the
/// caller's thread pool; replay sits below the layer that owns one).
using ParallelFor = std::function<void(int64_t n, const std::function<void(int64_t)>& f)>;

class PopulationBatcher {
 public:
  /// Member m's rows are buffers[m]->sample(batch_size, beta) exactly; indices are member-major
  /// (member m's at [m * B, (m + 1) * B)). All buffers must share obs shape, dtype and T, and hold at
  /// least batch_size sampleable transitions (else std::invalid_argument naming the member). With
  /// device storage (all members or none, on one storage device) the observations are gathered
  /// there: only the source rows and the small columns cross, in one copy.
  /// The members sample on `parallel` when given, else one after another; the batch is the same.
  Batch sample(const std::vector<ReplayBuffer*>& buffers, int64_t batch_size, double beta, const torch::Device& device,
               const ParallelFor& parallel = nullptr);
  /// Bytes of the host batch blocks kept for reuse (the host path's; the device path keeps none).
  size_t bytes() const { return blocks_.bytes(); }

 private:
  Batch sample_on_device(const std::vector<ReplayBuffer*>& buffers, int64_t batch_size, double beta,
                         const torch::Device& device, const ParallelFor& parallel);

  BatchBlocks blocks_;
};

}  // namespace mdqn::replay
