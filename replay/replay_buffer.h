#pragma once
// The replay buffer the DQN learner talks to: full-state-sequence storage (each observation stored
// once) plus a uniform or prioritized sampler, returning LibTorch batches (docs/replay.md).
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include "replay/batch_blocks.h"
#include "replay/device_observations.h"
#include "replay/replay_config.h"
#include "replay/rng.h"
#include "replay/sampler.h"
#include "replay/sequence_store.h"

namespace mdqn::replay {

/// One minibatch. B = batch size, T = sequence length.
struct Batch {
  torch::Tensor obs;       ///< (B, T, *obs_shape) float32 (uint8 for frame storage): s_t
  torch::Tensor next_obs;  ///< (B, T, *obs_shape): s_{t+k}, k = n-step length (k < n at episode ends)
  torch::Tensor actions;   ///< (B) int64: a_t
  torch::Tensor rewards;   ///< (B) float32: sum_{i<k} gamma^i r_{t+i}
  /// (B) float32: gamma^k if the target bootstraps from s_{t+k}; 0 if terminated, or truncated
  /// with bootstrap_truncated == false.
  torch::Tensor bootstrap;
  torch::Tensor weights;         ///< (B) float32 IS weights in (0, 1] (all 1 for the uniform sampler)
  std::vector<int64_t> indices;  ///< slot of each row, for update_priorities
};

/// Host memory that one member's sampled rows are written into (a slice of a population batch, or a
/// whole single batch): obs and next_obs take B * T * obs_bytes bytes each, row by row; the others B
/// values each. A batch gathered from device storage sets obs_rows and next_rows instead (B * T
/// rows of the device observation copy each, SequenceStore::obs_rows numbering).
struct BatchSlice {
  uint8_t* obs = nullptr;
  uint8_t* next_obs = nullptr;
  int64_t* obs_rows = nullptr;
  int64_t* next_rows = nullptr;
  int64_t* actions = nullptr;
  float* rewards = nullptr;
  float* bootstrap = nullptr;
  float* weights = nullptr;
  int64_t* indices = nullptr;
};

/// The rows from `row0` on of a host batch (contiguous tensors, indices sized) as a BatchSlice.
BatchSlice host_slice(Batch& b, int64_t row0);

/// A batch of B sequences of T observations of `obs_shape` with random contents (normal observations,
/// uniform actions in [0, num_actions), rewards in [0, 1), bootstrap 0.8, IS weights in [0.5, 1)) on
/// `device`, from torch's generator; no indices. For timing and testing a learner without an env.
/// With members = P > 0 the batch is a population batch: every tensor gets a leading (P) axis.
Batch random_batch(int64_t B, int64_t T, const std::vector<int64_t>& obs_shape, int64_t num_actions,
                   torch::Device device, int64_t members = 0);

/// Stores an episode stream and samples sequences from it.
///
///   begin_episode(o_0); add(a_0, r_0, o_1, term, trunc); add(a_1, r_1, o_2, ...); ...
///
/// Transition t of an episode is (s_t, a_t, r_t, s_{t+1}) with s_t = [o_{t-T+1} .. o_t], padded at
/// the episode start (config `padding`). The newest `capacity` transitions are kept (FIFO).
/// Not thread-safe: one actor/learner thread at a time.
class ReplayBuffer {
 public:
  /// cfg: see ReplayConfig; obs_shape: shape of one observation (all dims >= 1); sequence_length:
  /// T >= 1; gamma in [0, 1] (n-step discount); seed: sampling RNG; storage_device: where the
  /// observation copy of cfg.device_storage lives (the training device; unused without it). Bad
  /// values throw std::invalid_argument naming the argument.
  ReplayBuffer(const ReplayConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length, double gamma,
               uint64_t seed, torch::Device storage_device = torch::kCPU);
  ~ReplayBuffer();
  ReplayBuffer(const ReplayBuffer&) = delete;
  ReplayBuffer& operator=(const ReplayBuffer&) = delete;
  ReplayBuffer(ReplayBuffer&&) noexcept = default;
  ReplayBuffer& operator=(ReplayBuffer&&) noexcept = default;

  /// Starts a new episode with o_0. If the previous episode is still open (no terminated/truncated
  /// flag yet), it is closed as truncated first.
  void begin_episode(const std::vector<float>& first_obs);
  /// o_{t+1} after taking a_t (>= 0) in o_t and receiving r_t; terminated/truncated as Gymnasium.
  /// With uint8 storage the floats must be integers in [0, 255].
  void add(int64_t action, double reward, const std::vector<float>& next_obs, bool terminated, bool truncated);
  /// Typed frame path for obs_dtype "uint8" (no conversion; named apart so brace lists stay unambiguous).
  void begin_episode_frame(const std::vector<uint8_t>& first_frame);
  void add_frame(int64_t action, double reward, const std::vector<uint8_t>& next_frame, bool terminated,
                 bool truncated);

  /// Sampleable transitions: the stored ones, less the (at most n_step - 1) newest of the running
  /// episode whose n-step return is not known yet. Equals stored() for n_step 1.
  int64_t size() const;
  int64_t stored() const { return store_.stored(); }
  int64_t capacity() const { return cfg_.capacity; }

  /// Samples batch_size transitions (with replacement) and their IS weights. batch_size must be in
  /// [1, size()], beta in [0, 1]. On a CUDA device, rows are assembled in pinned host memory and
  /// copied asynchronously. With device storage, the observations are gathered on
  /// storage_device() instead and only row numbers and the small columns cross (the batch is then
  /// moved to `device` if that is another one); the batch is the same either way.
  Batch sample(int64_t batch_size, double beta, const torch::Device& device = torch::kCPU);
  /// sample()'s draws written into caller-provided host memory (the population batch assembles its
  /// members' slices this way, in parallel: each buffer draws from its own generator). A slice with
  /// obs_rows set gets source rows for gather_device() instead of observations (device storage only).
  void sample_into(int64_t batch_size, double beta, const BatchSlice& out);

  /// Whether the observations are also kept on storage_device() (cfg.device_storage).
  bool device_storage() const { return device_obs_ != nullptr; }
  /// The device of the copy, with its index ("cuda:0" for "cuda"); the constructor's argument
  /// without device storage.
  const torch::Device& storage_device() const { return storage_device_; }
  /// Brings the device copy up to date with the observations added since the last call (one copy and
  /// one index_copy_ when there are any). No-op without device storage.
  void flush_device();
  /// flush_device() in steps, for a caller that ships the rows in a block of its own (the
  /// population batch, in its sample's block): the bytes they take (after any rare bulk transfer),
  /// writing them to host memory, and applying them once they are on storage_device(). See
  /// DeviceObservations; 0 bytes and no-ops without device storage.
  int64_t device_flush_bytes();
  void pack_device_flush(uint8_t* dst) const;
  void unpack_device_flush(const torch::Tensor& packed);
  /// Gathers the device copy's rows `rows` (int64 on storage_device(), as sample_into wrote them)
  /// into `out`, a contiguous (rows.numel(), obs elements) tensor of the obs dtype on
  /// storage_device(). The rows added since the last flush must have been applied.
  void gather_device(const torch::Tensor& rows, torch::Tensor out) const;
  /// Bytes of one stored observation (4 per element for float32 storage, 1 for uint8).
  int64_t obs_bytes() const { return obs_elems_ * elem_bytes_; }
  /// Elements of one observation, and their stored type (kUInt8 or kFloat32, cfg.obs_dtype).
  int64_t obs_elems() const { return obs_elems_; }
  torch::ScalarType obs_scalar_type() const { return uint8_ ? torch::kUInt8 : torch::kFloat32; }
  /// The batch of the given slots (weights 1), e.g. to inspect stored sequences.
  Batch gather(const std::vector<int64_t>& indices, const torch::Device& device = torch::kCPU) const;

  /// New |TD errors| of the rows of the last batch (same order as Batch::indices). Every value must
  /// be finite and >= 0 and every index a sampleable slot; otherwise std::invalid_argument and no
  /// priority changes. No-op (after validation) for the uniform sampler.
  void update_priorities(const std::vector<int64_t>& indices, const std::vector<double>& abs_td);

  /// Writes the full state (observations, transitions, priorities, counters, RNG) atomically.
  void save(const std::string& path) const;
  /// Restores a save() of a buffer with the same configuration; a different one throws
  /// std::runtime_error naming the first differing setting.
  void load(const std::string& path);

  /// Bytes held by storage, metadata, sampler, scratch and the batch blocks kept for reuse: the sum
  /// of resident_parts(), each measured from its container's capacity.
  size_t resident_bytes() const;
  std::vector<std::pair<std::string, size_t>> resident_parts() const;
  const ReplayConfig& config() const { return cfg_; }
  const std::vector<int64_t>& obs_shape() const { return obs_shape_; }
  int64_t sequence_length() const { return sequence_length_; }
  /// The sampler, e.g. for priority diagnostics (a PrioritizedSampler when sampler == "prioritized").
  const Sampler& sampler() const { return *sampler_; }

 private:
  const uint8_t* to_storage(const std::vector<float>& obs, const char* who);
  void check_size(size_t n, const char* who) const;
  void apply(const ReadyRange& ready);
  Batch assemble(const int64_t* slots, const float* weights, int64_t n, const torch::Device& device) const;
  Batch sample_on_device(int64_t batch_size, double beta, const torch::Device& device);
  void note_written();
  void write_rows(const int64_t* slots, const float* weights, int64_t n, const BatchSlice& out) const;
  void check_sample(int64_t batch_size, double beta) const;
  std::string fingerprint() const;

  ReplayConfig cfg_;
  std::vector<int64_t> obs_shape_;
  int64_t sequence_length_;
  double gamma_;
  bool uint8_ = false;
  int64_t obs_elems_ = 1;
  int64_t elem_bytes_ = 4;
  SequenceStore store_;
  std::unique_ptr<Sampler> sampler_;
  Rng rng_;
  std::vector<uint8_t> convert_;  // float -> uint8 scratch, reused
  std::vector<float> weight_scratch_;
  // Batch blocks of the last assemble(), reused once the caller has dropped that batch.
  mutable BatchBlocks blocks_;
  torch::Device storage_device_;
  std::unique_ptr<DeviceObservations> device_obs_;  // null without device storage
};

/// The batch's tensors moved to `device` (a no-op for those already there).
void move_batch(Batch& b, const torch::Device& device);

/// beta annealed linearly from beta0 at step 0 to 1 at total_steps (then held at 1).
double annealed_beta(double beta0, int64_t step, int64_t total_steps);

/// Bytes the authors' scheme needs: two T x obs copies per transition (plus nothing else).
size_t naive_sequence_bytes(int64_t capacity, int64_t obs_bytes, int64_t sequence_length);

}  // namespace mdqn::replay
