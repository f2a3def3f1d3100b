// ReplayBuffer: validation, episode stream intake, batch assembly, checkpoints (see replay_buffer.h).
#include "replay/replay_buffer.h"

#include "fields/field_check.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>
#include <stdexcept>

namespace mdqn::replay {
namespace {

// Format 2: compact metadata (derived n-step data, 4-bit flags, narrow actions), float32 priorities.
constexpr char kMagic[8] = {'M', 'D', 'Q', 'N', 'R', 'P', 'L', '2'};

[[noreturn]] void bad(const std::string& what, const std::string& expected, const std::string& got) {
  throw std::invalid_argument("ReplayBuffer: " + what + " must be " + expected + ", got " + got);
}

std::string shape_text(const std::vector<int64_t>& s) {
  std::string out = "[";
  for (size_t i = 0; i < s.size(); ++i) out += (i ? ", " : "") + std::to_string(s[i]);
  return out + "]";
}

SequenceStore::Options store_options(const ReplayConfig& c, const std::vector<int64_t>& shape, int64_t T,
                                     double gamma) {
  // The config's own field list (replay_config.cpp) checks every field and its rules, with the
  // ranges and messages of the YAML reader.
  fields::check_fields(c, "ReplayBuffer: cfg");
  if (T < 1) bad("sequence_length", ">= 1", std::to_string(T));
  if (shape.empty()) bad("obs_shape", "non-empty", "[]");
  int64_t elems = 1;
  for (int64_t d : shape) {
    if (d < 1) bad("obs_shape", "all dimensions >= 1", shape_text(shape));
    elems *= d;
  }
  if (!(gamma >= 0.0 && gamma <= 1.0)) bad("gamma", "in [0, 1]", std::to_string(gamma));
  SequenceStore::Options o;
  o.capacity = c.capacity;
  o.obs_bytes = elems * (c.obs_dtype == "uint8" ? 1 : 4);
  o.sequence_length = T;
  o.last_state = c.storage == "last_state";
  o.padding = c.padding == "zero" ? Padding::kZero : Padding::kRepeat;
  o.n_step = c.n_step;
  o.gamma = gamma;
  o.bootstrap_truncated = c.bootstrap_truncated;
  return o;
}

}  // namespace

ReplayBuffer::ReplayBuffer(const ReplayConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length,
                           double gamma, uint64_t seed, torch::Device storage_device)
    : cfg_(cfg),
      obs_shape_(std::move(obs_shape)),
      sequence_length_(sequence_length),
      gamma_(gamma),
      store_(store_options(cfg, obs_shape_, sequence_length, gamma)),
      rng_(seed),
      storage_device_(storage_device) {
  uint8_ = cfg.obs_dtype == "uint8";
  elem_bytes_ = uint8_ ? 1 : 4;
  for (int64_t d : obs_shape_) obs_elems_ *= d;
  if (cfg.sampler == "uniform") {
    sampler_ = std::make_unique<UniformSampler>(cfg.capacity);
  } else {
    PrioritizedOptions p;
    p.alpha = cfg.alpha;
    p.eps = cfg.priority_eps;
    p.clip_td = cfg.clip_priority_td;
    p.global_max = cfg.weight_norm == "global_max";
    sampler_ = std::make_unique<PrioritizedSampler>(cfg.capacity, p);
  }
  if (uint8_) convert_.resize(static_cast<size_t>(obs_elems_));
  if (cfg.device_storage) {
    if (storage_device.is_cuda() && !torch::cuda::is_available())
      bad("storage_device", "a device this LibTorch sees", "'" + storage_device.str() + "' (no CUDA device)");
    device_obs_ = std::make_unique<DeviceObservations>(store_, storage_device, obs_scalar_type(),
                                                       obs_elems_);
    // The device the copy landed on, with its index ("cuda" becomes "cuda:0"), so that buffers on
    // one device compare equal however it was named.
    storage_device_ = device_obs_->device();
  }
}

ReplayBuffer::~ReplayBuffer() = default;

void ReplayBuffer::check_size(size_t n, const char* who) const {
  if (static_cast<int64_t>(n) != obs_elems_)
    throw std::invalid_argument(std::string("ReplayBuffer::") + who + ": observation must have " +
                                std::to_string(obs_elems_) + " values (shape " + shape_text(obs_shape_) + "), got " +
                                std::to_string(n));
}

const uint8_t* ReplayBuffer::to_storage(const std::vector<float>& obs, const char* who) {
  check_size(obs.size(), who);
  if (!uint8_) return reinterpret_cast<const uint8_t*>(obs.data());
  for (size_t i = 0; i < obs.size(); ++i) {
    const float v = obs[i];
    if (!(v >= 0.f && v <= 255.f))
      throw std::invalid_argument(std::string("ReplayBuffer::") + who +
                                  ": uint8 storage needs values in [0, 255], got " + std::to_string(v) +
                                  " at element " + std::to_string(i));
    convert_[i] = static_cast<uint8_t>(std::lround(v));
  }
  return convert_.data();
}

void ReplayBuffer::apply(const ReadyRange& ready) {
  // A slot that was ready already keeps its priority (an episode cut only rewrites its n-step data).
  for (int64_t g = ready.begin; g < ready.end; ++g) {
    const int64_t s = g % cfg_.capacity;
    if (!sampler_->is_ready(s)) sampler_->set_ready(s);
  }
}

void ReplayBuffer::note_written() {
  if (device_obs_) device_obs_->note(store_, store_.last_written_row());
}

void ReplayBuffer::begin_episode(const std::vector<float>& first_obs) {
  apply(store_.begin_episode(to_storage(first_obs, "begin_episode")));
  note_written();
}

void ReplayBuffer::begin_episode_frame(const std::vector<uint8_t>& first_frame) {
  if (!uint8_)
    throw std::invalid_argument(
        "ReplayBuffer::begin_episode_frame: uint8 frames need cfg.obs_dtype 'uint8', got 'float32'");
  check_size(first_frame.size(), "begin_episode");
  apply(store_.begin_episode(first_frame.data()));
  note_written();
}

void ReplayBuffer::add(int64_t action, double reward, const std::vector<float>& next_obs, bool terminated,
                       bool truncated) {
  if (action < 0 || action > INT32_MAX) bad("add: action", "in [0, 2^31)", std::to_string(action));
  if (!std::isfinite(reward)) bad("add: reward", "finite", std::to_string(reward));
  const uint8_t* data = to_storage(next_obs, "add");
  int64_t slot = 0;
  // The slot's previous transition is evicted before the new one can be sampled.
  const int64_t next_slot = store_.total_added() % cfg_.capacity;
  if (store_.episode_open()) sampler_->clear(next_slot);
  apply(store_.add(action, reward, data, terminated, truncated, &slot));
  note_written();
}

void ReplayBuffer::add_frame(int64_t action, double reward, const std::vector<uint8_t>& next_frame, bool terminated,
                             bool truncated) {
  if (!uint8_)
    throw std::invalid_argument("ReplayBuffer::add_frame: uint8 frames need cfg.obs_dtype 'uint8', got 'float32'");
  if (action < 0 || action > INT32_MAX) bad("add: action", "in [0, 2^31)", std::to_string(action));
  if (!std::isfinite(reward)) bad("add: reward", "finite", std::to_string(reward));
  check_size(next_frame.size(), "add");
  int64_t slot = 0;
  const int64_t next_slot = store_.total_added() % cfg_.capacity;
  if (store_.episode_open()) sampler_->clear(next_slot);
  apply(store_.add(action, reward, next_frame.data(), terminated, truncated, &slot));
  note_written();
}

int64_t ReplayBuffer::size() const { return sampler_->size(); }

Batch ReplayBuffer::assemble(const int64_t* slots, const float* weights, int64_t n, const torch::Device& device) const {
  Batch b;
  blocks_.host_batch({n}, sequence_length_, obs_shape_, obs_scalar_type(), device.is_cuda(), b);
  b.indices.resize(static_cast<size_t>(n));
  write_rows(slots, weights, n, host_slice(b, 0));
  if (device.is_cuda()) blocks_.to_device(device, b);
  return b;
}

void ReplayBuffer::write_rows(const int64_t* slots, const float* weights, int64_t n, const BatchSlice& out) const {
  const int64_t seq_bytes = sequence_length_ * obs_elems_ * elem_bytes_;
  const int64_t T = sequence_length_;
  for (int64_t i = 0; i < n; ++i) {
    const SequenceStore::Row row =
        out.obs_rows ? store_.row_sources(slots[i], out.obs_rows + i * T, out.next_rows + i * T)
                     : store_.write_row(slots[i], out.obs + i * seq_bytes, out.next_obs + i * seq_bytes);
    out.actions[i] = row.action;
    out.rewards[i] = row.ret;
    out.bootstrap[i] = row.bootstrap;
    out.weights[i] = weights ? weights[i] : 1.f;
    out.indices[i] = slots[i];
  }
}

void ReplayBuffer::check_sample(int64_t batch_size, double beta) const {
  if (batch_size < 1) bad("sample: batch_size", ">= 1", std::to_string(batch_size));
  if (batch_size > size())
    bad("sample: batch_size", "<= the number of sampleable transitions (" + std::to_string(size()) + ")",
        std::to_string(batch_size));
  if (!(beta >= 0.0 && beta <= 1.0)) bad("sample: beta", "in [0, 1]", std::to_string(beta));
}

void ReplayBuffer::sample_into(int64_t batch_size, double beta, const BatchSlice& out) {
  check_sample(batch_size, beta);
  if (out.obs_rows && !device_obs_)
    throw std::logic_error("ReplayBuffer::sample_into: source rows need cfg.device_storage");
  // The slots and weights are drawn straight into the slice, which the rows then read back.
  sampler_->sample(batch_size, beta, rng_, out.indices, out.weights);
  write_rows(out.indices, out.weights, batch_size, out);
}

Batch ReplayBuffer::sample(int64_t batch_size, double beta, const torch::Device& device) {
  check_sample(batch_size, beta);
  if (device_obs_) return sample_on_device(batch_size, beta, device);
  std::vector<int64_t> slots(static_cast<size_t>(batch_size));
  weight_scratch_.resize(static_cast<size_t>(batch_size));
  sampler_->sample(batch_size, beta, rng_, slots.data(), weight_scratch_.data());
  return assemble(slots.data(), weight_scratch_.data(), batch_size, device);
}

Batch ReplayBuffer::sample_on_device(int64_t batch_size, double beta, const torch::Device& device) {
  // The same draws as the host path (sampler, then rows), with row numbers in place of the bytes.
  // One copy carries the rows noted since the last flush and the batch's own block; s_t and
  // s_{t+k} are one gather, since their source rows are adjacent in the block.
  const SourceBlock host({batch_size}, sequence_length_, device_flush_bytes(), storage_device_.is_cuda());
  pack_device_flush(host.prefix());
  Batch b;
  b.indices.resize(static_cast<size_t>(batch_size));
  const BatchSlice out = host.slice(0, b.indices.data());
  sampler_->sample(batch_size, beta, rng_, out.indices, out.weights);
  write_rows(out.indices, out.weights, batch_size, out);
  const SourceBlock on = host.to(storage_device_);
  unpack_device_flush(on.prefix_tensor());
  on.columns(b);
  std::vector<int64_t> shape = {2, batch_size, sequence_length_};
  shape.insert(shape.end(), obs_shape_.begin(), obs_shape_.end());
  const torch::Tensor pair = torch::empty(
      shape, torch::TensorOptions().dtype(obs_scalar_type()).device(storage_device_));
  gather_device(on.sources().view(-1), pair.view({-1, obs_elems_}));
  b.obs = pair[0];
  b.next_obs = pair[1];
  if (device != storage_device_) move_batch(b, device);
  return b;
}

void ReplayBuffer::flush_device() {
  if (device_obs_) device_obs_->flush(store_);
}

int64_t ReplayBuffer::device_flush_bytes() { return device_obs_ ? device_obs_->prepare(store_) : 0; }

void ReplayBuffer::pack_device_flush(uint8_t* dst) const {
  if (device_obs_) device_obs_->pack(store_, dst);
}

void ReplayBuffer::unpack_device_flush(const torch::Tensor& packed) {
  if (device_obs_) device_obs_->unpack(packed);
}

void ReplayBuffer::gather_device(const torch::Tensor& rows, torch::Tensor out) const {
  if (!device_obs_) throw std::logic_error("ReplayBuffer::gather_device: needs cfg.device_storage");
  device_obs_->gather_into(rows, std::move(out));
}

Batch ReplayBuffer::gather(const std::vector<int64_t>& indices, const torch::Device& device) const {
  if (indices.empty()) bad("gather: indices", "non-empty", "an empty list");
  for (int64_t s : indices)
    if (!store_.ready(s))
      bad("gather: index", "a sampleable slot in [0, " + std::to_string(cfg_.capacity) + ")", std::to_string(s));
  return assemble(indices.data(), nullptr, static_cast<int64_t>(indices.size()), device);
}

void ReplayBuffer::update_priorities(const std::vector<int64_t>& indices, const std::vector<double>& abs_td) {
  if (indices.size() != abs_td.size())
    bad("update_priorities: abs_td", "as long as indices (" + std::to_string(indices.size()) + ")",
        std::to_string(abs_td.size()) + " values");
  // Validate everything first: a bad value must leave every priority untouched.
  for (size_t j = 0; j < indices.size(); ++j) {
    const int64_t s = indices[j];
    if (s < 0 || s >= cfg_.capacity || !sampler_->is_ready(s))
      bad("update_priorities: indices[" + std::to_string(j) + "]",
          "a sampleable slot in [0, " + std::to_string(cfg_.capacity) + ")", std::to_string(s));
    if (!std::isfinite(abs_td[j]) || abs_td[j] < 0.0)
      bad("update_priorities: abs_td[" + std::to_string(j) + "]", "finite and >= 0", std::to_string(abs_td[j]));
  }
  sampler_->update(indices, abs_td);
}

std::string ReplayBuffer::fingerprint() const {
  std::ostringstream f;
  f.precision(17);
  f << "capacity=" << cfg_.capacity << "\nsampler=" << cfg_.sampler << "\nstorage=" << cfg_.storage
    << "\npadding=" << cfg_.padding << "\nalpha=" << cfg_.alpha << "\npriority_eps=" << cfg_.priority_eps
    << "\nclip_priority_td=" << cfg_.clip_priority_td << "\nweight_norm=" << cfg_.weight_norm
    << "\nn_step=" << cfg_.n_step << "\nbootstrap_truncated=" << cfg_.bootstrap_truncated
    << "\nobs_dtype=" << cfg_.obs_dtype << "\nobs_shape=" << shape_text(obs_shape_)
    << "\nsequence_length=" << sequence_length_ << "\ngamma=" << gamma_ << "\n";
  return f.str();
}

void ReplayBuffer::save(const std::string& path) const {
  // Write to a sibling file and rename, so a crash mid-write never leaves a torn checkpoint.
  const std::string tmp = path + ".tmp";
  {
    BinaryWriter w(tmp);
    w.raw(kMagic, sizeof(kMagic));
    w.str(fingerprint());
    w.str(rng_.state());
    store_.save(w);
    sampler_->save(w);
    w.close();
  }
  std::filesystem::rename(tmp, path);
}

void ReplayBuffer::load(const std::string& path) {
  BinaryReader r(path);
  char magic[sizeof(kMagic)];
  r.raw(magic, sizeof(magic), "header");
  if (std::memcmp(magic, kMagic, sizeof(kMagic) - 1) == 0 && magic[7] != kMagic[7])
    throw std::runtime_error("ReplayBuffer::load: " + path + " is a replay checkpoint of format " +
                             std::string(1, magic[7]) + "; this build reads format " + std::string(1, kMagic[7]) +
                             " only (the buffer layout changed): start from a fresh buffer or an older build");
  if (std::memcmp(magic, kMagic, sizeof(kMagic)) != 0)
    throw std::runtime_error("ReplayBuffer::load: " + path + " is not a replay checkpoint (bad header)");
  const std::string saved = r.str("configuration");
  const std::string mine = fingerprint();
  if (saved != mine) {
    std::istringstream a(saved), b(mine);
    std::string la, lb;
    while (std::getline(a, la) && std::getline(b, lb))
      if (la != lb) break;
    throw std::runtime_error("ReplayBuffer::load: " + path + " was saved with " + la + ", this buffer has " + lb +
                             " (the configuration must match)");
  }
  Rng rng;
  rng.set_state(r.str("rng state"));
  store_.load(r);
  sampler_->load(r);
  rng_ = rng;
  // The file holds the host rows only: the device copy is rebuilt from them.
  if (device_obs_) device_obs_->rebuild(store_);
}

std::vector<std::pair<std::string, size_t>> ReplayBuffer::resident_parts() const {
  auto parts = store_.resident_parts();
  parts.emplace_back(cfg_.sampler == "uniform" ? "uniform ready bits" : "sum tree (float32 leaves, double sums)",
                     sampler_->resident_bytes());
  parts.emplace_back("scratch (uint8 conversion, weights)",
                     convert_.capacity() + weight_scratch_.capacity() * sizeof(float));
  // The batch blocks kept for reuse are the buffer's memory too (sized by the batch, not by N).
  parts.emplace_back("batch blocks kept for reuse", blocks_.bytes());
  if (device_obs_) {
    // On storage_device() (host memory only when that is the CPU), on top of the host ring above.
    parts.emplace_back("device observation copy", device_obs_->bytes());
    parts.emplace_back("device copy: rows noted for the next flush", device_obs_->noted_bytes());
  }
  return parts;
}

size_t ReplayBuffer::resident_bytes() const {
  size_t total = 0;
  for (const auto& part : resident_parts()) total += part.second;
  return total;
}

BatchSlice host_slice(Batch& b, int64_t row0) {
  const int64_t row_bytes = b.obs.numel() / std::max<int64_t>(b.actions.numel(), 1) * b.obs.element_size();
  BatchSlice s;
  s.obs = static_cast<uint8_t*>(b.obs.data_ptr()) + row0 * row_bytes;
  s.next_obs = static_cast<uint8_t*>(b.next_obs.data_ptr()) + row0 * row_bytes;
  s.actions = b.actions.data_ptr<int64_t>() + row0;
  s.rewards = b.rewards.data_ptr<float>() + row0;
  s.bootstrap = b.bootstrap.data_ptr<float>() + row0;
  s.weights = b.weights.data_ptr<float>() + row0;
  s.indices = b.indices.data() + row0;
  return s;
}

void move_batch(Batch& b, const torch::Device& device) {
  // Asynchronous only towards a device: a tensor copied to the host must be readable on return.
  const bool non_blocking = !device.is_cpu();
  for (torch::Tensor* t : {&b.obs, &b.next_obs, &b.actions, &b.rewards, &b.bootstrap, &b.weights})
    if (t->defined()) *t = t->to(device, non_blocking);
}

double annealed_beta(double beta0, int64_t step, int64_t total_steps) {
  if (total_steps <= 0 || step >= total_steps) return 1.0;
  if (step <= 0) return beta0;
  return beta0 + (1.0 - beta0) * static_cast<double>(step) / static_cast<double>(total_steps);
}

size_t naive_sequence_bytes(int64_t capacity, int64_t obs_bytes, int64_t sequence_length) {
  return static_cast<size_t>(capacity) * 2 * static_cast<size_t>(sequence_length) * static_cast<size_t>(obs_bytes);
}

Batch random_batch(int64_t B, int64_t T, const std::vector<int64_t>& obs_shape, int64_t num_actions,
                   torch::Device device, int64_t members) {
  const auto o = torch::TensorOptions().device(device);
  std::vector<int64_t> rows = members > 0 ? std::vector<int64_t>{members, B} : std::vector<int64_t>{B};
  std::vector<int64_t> sh = rows;
  sh.push_back(T);
  sh.insert(sh.end(), obs_shape.begin(), obs_shape.end());
  Batch b;
  b.obs = torch::randn(sh, o);
  b.next_obs = torch::randn(sh, o);
  b.actions = torch::randint(0, num_actions, rows, o.dtype(torch::kInt64));
  b.rewards = torch::rand(rows, o);
  b.bootstrap = torch::full(rows, 0.8, o);
  b.weights = torch::rand(rows, o) * 0.5 + 0.5;
  return b;
}

}  // namespace mdqn::replay
