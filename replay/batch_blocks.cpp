#include "replay/batch_blocks.h"

#include "replay/replay_buffer.h"

namespace mdqn::replay {
namespace {

// Reuses `cache` when nobody holds it or a view of it any more and it has the wanted shape.
const torch::Tensor& block(torch::Tensor& cache, torch::IntArrayRef sizes, torch::ScalarType dtype, bool pinned) {
  // Both counts: `actions` is handed out as the cached tensor itself, the others as views of it.
  const bool free = cache.defined() && cache.use_count() == 1 && cache.storage().use_count() == 1;
  if (!free || cache.sizes() != sizes || cache.scalar_type() != dtype || cache.is_pinned() != pinned)
    cache = torch::empty(sizes, torch::TensorOptions().dtype(dtype).pinned_memory(pinned));
  return cache;
}

}  // namespace

void BatchBlocks::host_batch(const std::vector<int64_t>& rows, int64_t T, const std::vector<int64_t>& obs_shape,
                             torch::ScalarType obs_dtype, bool pinned, Batch& b) {
  std::vector<int64_t> pair_shape = {2};
  pair_shape.insert(pair_shape.end(), rows.begin(), rows.end());
  pair_shape.push_back(T);
  pair_shape.insert(pair_shape.end(), obs_shape.begin(), obs_shape.end());
  std::vector<int64_t> columns_shape = {3};
  columns_shape.insert(columns_shape.end(), rows.begin(), rows.end());
  const torch::Tensor& pair = block(pair_, pair_shape, obs_dtype, pinned);
  const torch::Tensor& columns = block(columns_, columns_shape, torch::kFloat32, pinned);
  b.obs = pair[0];
  b.next_obs = pair[1];
  b.actions = block(actions_, rows, torch::kInt64, pinned);
  b.rewards = columns[0];
  b.bootstrap = columns[1];
  b.weights = columns[2];
}

void BatchBlocks::to_device(const torch::Device& device, Batch& b) const {
  const torch::Tensor pair = pair_.to(device, /*non_blocking=*/true);
  const torch::Tensor columns = columns_.to(device, /*non_blocking=*/true);
  b.obs = pair[0];
  b.next_obs = pair[1];
  b.rewards = columns[0];
  b.bootstrap = columns[1];
  b.weights = columns[2];
  b.actions = actions_.to(device, /*non_blocking=*/true);
}

SourceBlock::SourceBlock(const std::vector<int64_t>& rows, int64_t T, int64_t prefix_bytes, bool pinned)
    : rows_(rows), T_(T), prefix_((prefix_bytes + 7) / 8 * 8) {
  const int64_t n = count();
  // [prefix | sources 2 n T int64 | actions n int64 | 3 n float32, padded to 8 bytes]
  block_ = torch::empty({prefix_ + 8 * (2 * n * T + n) + (3 * n + 1) / 2 * 8},
                        torch::TensorOptions().dtype(torch::kUInt8).pinned_memory(pinned));
}

int64_t SourceBlock::count() const {
  int64_t n = 1;
  for (int64_t r : rows_) n *= r;
  return n;
}

torch::Tensor SourceBlock::part(int64_t offset, int64_t len, torch::ScalarType dtype) const {
  return block_.narrow(0, offset, len * static_cast<int64_t>(c10::elementSize(dtype))).view(dtype);
}

BatchSlice SourceBlock::slice(int64_t row0, int64_t* indices) const {
  const int64_t n = count();
  auto* base = reinterpret_cast<int64_t*>(block_.data_ptr<uint8_t>() + prefix_);
  auto* floats = reinterpret_cast<float*>(base + 2 * n * T_ + n);
  BatchSlice s;
  s.obs_rows = base + row0 * T_;
  s.next_rows = base + (n + row0) * T_;
  s.actions = base + 2 * n * T_ + row0;
  s.rewards = floats + row0;
  s.bootstrap = floats + n + row0;
  s.weights = floats + 2 * n + row0;
  s.indices = indices;
  return s;
}

SourceBlock SourceBlock::to(const torch::Device& device) const {
  SourceBlock d = *this;
  d.block_ = block_.to(device, /*non_blocking=*/true);
  return d;
}

torch::Tensor SourceBlock::sources() const {
  std::vector<int64_t> shape = {2};
  shape.insert(shape.end(), rows_.begin(), rows_.end());
  shape.push_back(T_);
  return part(prefix_, 2 * count() * T_, torch::kInt64).view(shape);
}

void SourceBlock::columns(Batch& b) const {
  const int64_t n = count();
  b.actions = part(prefix_ + 8 * 2 * n * T_, n, torch::kInt64).view(rows_);
  std::vector<int64_t> shape = {3};
  shape.insert(shape.end(), rows_.begin(), rows_.end());
  const torch::Tensor cols = part(prefix_ + 8 * (2 * n * T_ + n), 3 * n, torch::kFloat32).view(shape);
  b.rewards = cols[0];
  b.bootstrap = cols[1];
  b.weights = cols[2];
}

size_t BatchBlocks::bytes() const {
  size_t n = 0;
  for (const torch::Tensor* t : {&pair_, &columns_, &actions_})
    if (t->defined()) n += t->storage().nbytes();
  return n;
}

}  // namespace mdqn::replay
