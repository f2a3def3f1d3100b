#include "replay/population_batch.h"

#include <mutex>
#include <stdexcept>
#include <string>

namespace mdqn::replay {
namespace {

[[noreturn]] void member_error(int64_t m, const std::string& what) {
  throw std::invalid_argument("PopulationBatcher::sample: member " + std::to_string(m) + what);
}

void check_members(const std::vector<ReplayBuffer*>& buffers, int64_t batch_size) {
  if (buffers.empty()) throw std::invalid_argument("PopulationBatcher::sample: no member buffers");
  const ReplayBuffer& first = *buffers.front();
  for (size_t i = 0; i < buffers.size(); ++i) {
    const auto m = static_cast<int64_t>(i);
    const ReplayBuffer& b = *buffers[i];
    if (b.obs_shape() != first.obs_shape() || b.sequence_length() != first.sequence_length() ||
        b.config().obs_dtype != first.config().obs_dtype)
      member_error(m, "'s buffer differs from member 0's in obs shape, sequence length or obs dtype");
    if (b.device_storage() != first.device_storage())
      member_error(m, std::string("'s buffer has replay.device_storage ") + (b.device_storage() ? "on" : "off") +
                          ", member 0's " + (first.device_storage() ? "on" : "off") + " (all members must agree)");
    if (b.device_storage() && b.storage_device() != first.storage_device())
      member_error(m, "'s buffer stores its observations on " + b.storage_device().str() + ", member 0's on " +
                          first.storage_device().str());
    if (b.size() < batch_size)
      member_error(m, " holds " + std::to_string(b.size()) + " sampleable transitions, fewer than batch_size " +
                          std::to_string(batch_size));
  }
}

// work(m) for every member, on `parallel` when given (each member writes only its own slice of the
// batch and draws from its own generator, so the result does not depend on how the members are
// spread over threads); the first error names its member.
void for_members(int64_t P, const ParallelFor& parallel, const std::function<void(int64_t)>& work) {
  std::mutex mu;
  std::string error;
  const std::function<void(int64_t)> guarded = [&](int64_t m) {
    try {
      work(m);
    } catch (const std::exception& e) {
      const std::lock_guard<std::mutex> lock(mu);
      if (error.empty()) error = "member " + std::to_string(m) + ": " + e.what();
    }
  };
  if (parallel) {
    parallel(P, guarded);
  } else {
    for (int64_t m = 0; m < P; ++m) guarded(m);
  }
  if (!error.empty()) throw std::invalid_argument("PopulationBatcher::sample: " + error);
}

}  // namespace

Batch PopulationBatcher::sample(const std::vector<ReplayBuffer*>& buffers, int64_t batch_size, double beta,
                                const torch::Device& device, const ParallelFor& parallel) {
  check_members(buffers, batch_size);
  if (buffers.front()->device_storage()) return sample_on_device(buffers, batch_size, beta, device, parallel);
  const ReplayBuffer& first = *buffers.front();
  const auto P = static_cast<int64_t>(buffers.size());
  Batch batch;
  blocks_.host_batch({P, batch_size}, first.sequence_length(), first.obs_shape(), first.obs_scalar_type(),
                     device.is_cuda(), batch);
  batch.indices.resize(static_cast<size_t>(P * batch_size));
  for_members(P, parallel, [&](int64_t m) {
    buffers[static_cast<size_t>(m)]->sample_into(batch_size, beta, host_slice(batch, m * batch_size));
  });
  if (device.is_cuda()) blocks_.to_device(device, batch);
  return batch;
}

Batch PopulationBatcher::sample_on_device(const std::vector<ReplayBuffer*>& buffers, int64_t batch_size, double beta,
                                          const torch::Device& device, const ParallelFor& parallel) {
  const ReplayBuffer& first = *buffers.front();
  const auto P = static_cast<int64_t>(buffers.size());
  const int64_t T = first.sequence_length();
  const torch::Device& storage = first.storage_device();
  // One copy carries every member's rows noted since its last flush (member m's at flush[m]) and the
  // batch's source rows and columns.
  std::vector<int64_t> flush(static_cast<size_t>(P) + 1, 0);
  for (int64_t m = 0; m < P; ++m)
    flush[m + 1] = flush[m] + (buffers[static_cast<size_t>(m)]->device_flush_bytes() + 7) / 8 * 8;
  const SourceBlock host({P, batch_size}, T, flush[P], storage.is_cuda());
  Batch batch;
  batch.indices.resize(static_cast<size_t>(P * batch_size));
  for_members(P, parallel, [&](int64_t m) {
    ReplayBuffer& b = *buffers[static_cast<size_t>(m)];
    b.pack_device_flush(host.prefix() + flush[m]);
    b.sample_into(batch_size, beta, host.slice(m * batch_size, batch.indices.data() + m * batch_size));
  });
  const SourceBlock on = host.to(storage);
  const torch::Tensor packed = on.prefix_tensor();
  for (int64_t m = 0; m < P; ++m)
    buffers[static_cast<size_t>(m)]->unpack_device_flush(packed.narrow(0, flush[m], flush[m + 1] - flush[m]));
  on.columns(batch);
  std::vector<int64_t> shape = {2, P, batch_size, T};
  shape.insert(shape.end(), first.obs_shape().begin(), first.obs_shape().end());
  const torch::Tensor pair = torch::empty(shape, torch::TensorOptions().dtype(first.obs_scalar_type()).device(storage));
  // s_t and s_{t+k} of a member are two gathers: each goes straight into its contiguous block of the
  // (2, P, ...) batch, whose obs and next_obs then are plain views, as on the host path.
  // Flat views first: one view op per gather for the rows and one for the output (the per-op cost is
  // of the order of the gather itself at highway's shapes).
  const torch::Tensor sources = on.sources().view({2 * P, batch_size * T});
  const torch::Tensor out = pair.view({2 * P, batch_size * T, first.obs_elems()});
  for (int64_t i = 0; i < 2 * P; ++i)
    buffers[static_cast<size_t>(i % P)]->gather_device(sources.select(0, i), out.select(0, i));
  batch.obs = pair[0];
  batch.next_obs = pair[1];
  if (device != storage) move_batch(batch, device);
  return batch;
}

}  // namespace mdqn::replay
