#pragma once
// The host memory a replay batch is assembled in: three blocks (s_t and s_{t+k} together, the float
// columns together, the actions), pinned for a CUDA batch, and kept for the next batch once the
// caller has dropped the previous one. A fresh multi-megabyte allocation per batch costs page faults
// and kernel zeroing comparable to the row copies themselves.
#include <cstdint>
#include <vector>

#include <torch/torch.h>

namespace mdqn::replay {

struct Batch;

class BatchBlocks {
 public:
  /// A host batch whose tensors are views of the blocks: obs and next_obs (*rows, T, *obs_shape) of
  /// `obs_dtype`, actions (*rows) int64, rewards / bootstrap / weights (*rows) float32. `rows` is
  /// {B} for a single batch and {P, B} for a population batch. Indices are not touched.
  void host_batch(const std::vector<int64_t>& rows, int64_t T, const std::vector<int64_t>& obs_shape,
                  torch::ScalarType obs_dtype, bool pinned, Batch& b);
  /// The tensors of the last host_batch on `device`, one asynchronous copy per block.
  void to_device(const torch::Device& device, Batch& b) const;
  /// Bytes held by the blocks.
  size_t bytes() const;

 private:
  torch::Tensor pair_, columns_, actions_;
};

}  // namespace mdqn::replay
