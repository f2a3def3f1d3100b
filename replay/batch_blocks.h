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
struct BatchSlice;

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

/// The host block of a batch gathered from device storage (ReplayConfig::device_storage), so that
/// one copy carries all of the batch but its observations: a prefix (the rows noted by the members'
/// device copies since their last flush, DeviceObservations::pack), the source rows of s_t and
/// s_{t+k} ((2, *rows, T) int64, SequenceStore::obs_rows numbering), the actions (int64) and the
/// float columns. Each batch gets a fresh block: its asynchronous copy may still read it when
/// sampling returns, and the pinned caching allocator hands a block out again only once the copies
/// recorded on it have completed.
class SourceBlock {
 public:
  /// A host block for `rows` ({B} or {P, B}) of T positions after prefix_bytes bytes, pinned when
  /// `pinned`.
  SourceBlock(const std::vector<int64_t>& rows, int64_t T, int64_t prefix_bytes, bool pinned);
  /// Host memory of the prefix.
  uint8_t* prefix() const { return block_.data_ptr<uint8_t>(); }
  /// The prefix as a uint8 tensor (on the block's device).
  torch::Tensor prefix_tensor() const { return block_.narrow(0, 0, prefix_); }
  /// Host memory for the rows from `row0` on: source rows and columns, with `indices` as given.
  BatchSlice slice(int64_t row0, int64_t* indices) const;
  /// The block on `device`: one asynchronous copy (the block itself on its own device).
  SourceBlock to(const torch::Device& device) const;
  /// Source rows of s_t ([0]) and s_{t+k} ([1]): (2, *rows, T).
  torch::Tensor sources() const;
  /// Sets b's actions, rewards, bootstrap and weights to views of the block.
  void columns(Batch& b) const;

 private:
  int64_t count() const;
  /// `len` elements of `dtype` from byte `offset` on (a multiple of the element size).
  torch::Tensor part(int64_t offset, int64_t len, torch::ScalarType dtype) const;

  torch::Tensor block_;  // uint8
  std::vector<int64_t> rows_;
  int64_t T_ = 1;
  int64_t prefix_ = 0;  // bytes, a multiple of 8
};

}  // namespace mdqn::replay
