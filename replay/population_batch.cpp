#include "replay/population_batch.h"

#include <ATen/Parallel.h>

#include <mutex>
#include <stdexcept>
#include <string>

namespace mdqn::replay {

Batch PopulationBatcher::sample(const std::vector<ReplayBuffer*>& buffers, int64_t batch_size, double beta,
                                const torch::Device& device) {
  if (buffers.empty()) throw std::invalid_argument("PopulationBatcher::sample: no member buffers");
  const ReplayBuffer& first = *buffers.front();
  const int64_t P = static_cast<int64_t>(buffers.size());
  for (int64_t m = 0; m < P; ++m) {
    const ReplayBuffer& b = *buffers[static_cast<size_t>(m)];
    if (b.obs_shape() != first.obs_shape() || b.sequence_length() != first.sequence_length() ||
        b.config().obs_dtype != first.config().obs_dtype)
      throw std::invalid_argument("PopulationBatcher::sample: member " + std::to_string(m) +
                                  "'s buffer differs from member 0's in obs shape, sequence length or obs dtype");
    if (b.size() < batch_size)
      throw std::invalid_argument("PopulationBatcher::sample: member " + std::to_string(m) + " holds " +
                                  std::to_string(b.size()) + " sampleable transitions, fewer than batch_size " +
                                  std::to_string(batch_size));
  }
  Batch batch;
  const torch::ScalarType dtype = first.config().obs_dtype == "uint8" ? torch::kUInt8 : torch::kFloat32;
  blocks_.host_batch({P, batch_size}, first.sequence_length(), first.obs_shape(), dtype, device.is_cuda(), batch);
  batch.indices.resize(static_cast<size_t>(P * batch_size));
  // Each member writes only its own slice and draws from its own generator: the result does not
  // depend on how the members are spread over threads.
  std::mutex mu;
  std::string error;
  at::parallel_for(0, P, 1, [&](int64_t m0, int64_t m1) {
    for (int64_t m = m0; m < m1; ++m) {
      try {
        buffers[static_cast<size_t>(m)]->sample_into(batch_size, beta, host_slice(batch, m * batch_size));
      } catch (const std::exception& e) {
        const std::lock_guard<std::mutex> lock(mu);
        if (error.empty()) error = "member " + std::to_string(m) + ": " + e.what();
      }
    }
  });
  if (!error.empty()) throw std::invalid_argument("PopulationBatcher::sample: " + error);
  if (device.is_cuda()) blocks_.to_device(device, batch);
  return batch;
}

}  // namespace mdqn::replay
