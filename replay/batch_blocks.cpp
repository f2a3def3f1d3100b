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

size_t BatchBlocks::bytes() const {
  size_t n = 0;
  for (const torch::Tensor* t : {&pair_, &columns_, &actions_})
    if (t->defined()) n += t->storage().nbytes();
  return n;
}

}  // namespace mdqn::replay
