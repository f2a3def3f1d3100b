// replay.device_storage: batches gathered from the device copy of the observations equal the host
// path's (same seeds, same stream), for one buffer and a population, through ring wrap-around,
// episode starts, first-observation growth, flushes of a full list of noted rows and checkpoints;
// bad input. The [cuda] cases return with a WARN on a machine without a GPU.
#include "tests/support/catch_torch.h"

#include <memory>
#include <string>
#include <vector>

#include "replay/population_batch.h"
#include "replay/replay_buffer.h"
#include "tests/support/temp_dir.h"

using namespace mdqn::replay;

namespace {

// A deterministic episode stream: lengths 1..max_len, ended by termination, truncation or a bare
// reset (begin_episode on the open episode), now and then an episode re-begun before its first
// transition. Two feeders of one seed feed two buffers the same stream.
class Feeder {
 public:
  Feeder(uint64_t seed, int64_t elems, bool frames, int64_t max_len)
      : rng_(seed), elems_(elems), frames_(frames), max_len_(max_len) {}

  void feed(ReplayBuffer& b, int64_t steps) {
    for (int64_t i = 0; i < steps; ++i) {
      if (t_ == len_) begin(b);
      const bool last = ++t_ == len_;
      const auto action = static_cast<int64_t>(rng_.below(6));
      const double reward = rng_.uniform01() * 2.0 - 1.0;
      const bool term = last && ending_ == 0, trunc = last && ending_ == 1;
      if (frames_)
        b.add_frame(action, reward, frame(), term, trunc);
      else
        b.add(action, reward, vec(), term, trunc);
    }
  }

 private:
  void begin(ReplayBuffer& b) {
    const int restarts = rng_.below(8) == 0 ? 2 : 1;
    for (int k = 0; k < restarts; ++k) frames_ ? b.begin_episode_frame(frame()) : b.begin_episode(vec());
    len_ = static_cast<int64_t>(1 + rng_.below(static_cast<uint64_t>(max_len_)));
    ending_ = static_cast<int>(rng_.below(3));
    t_ = 0;
  }
  std::vector<float> vec() {
    std::vector<float> o(static_cast<size_t>(elems_));
    for (auto& v : o) v = static_cast<float>(rng_.uniform01() * 10.0 - 5.0);
    return o;
  }
  std::vector<uint8_t> frame() {
    std::vector<uint8_t> o(static_cast<size_t>(elems_));
    for (auto& v : o) v = static_cast<uint8_t>(rng_.below(256));
    return o;
  }

  Rng rng_;
  int64_t elems_;
  bool frames_;
  int64_t max_len_;
  int64_t len_ = 0, t_ = 0;
  int ending_ = 0;
};

void require_same(const Batch& a, const Batch& b) {
  REQUIRE(a.indices == b.indices);
  REQUIRE(a.obs.scalar_type() == b.obs.scalar_type());
  REQUIRE(torch::equal(a.obs.cpu(), b.obs.cpu()));
  REQUIRE(torch::equal(a.next_obs.cpu(), b.next_obs.cpu()));
  REQUIRE(torch::equal(a.actions.cpu(), b.actions.cpu()));
  REQUIRE(torch::equal(a.rewards.cpu(), b.rewards.cpu()));
  REQUIRE(torch::equal(a.bootstrap.cpu(), b.bootstrap.cpu()));
  REQUIRE(torch::equal(a.weights.cpu(), b.weights.cpu()));
}

// New priorities from the slots alone, so that two buffers given the same batch stay in step.
void update(ReplayBuffer& b, const std::vector<int64_t>& indices) {
  std::vector<double> td;
  for (int64_t i : indices) td.push_back(0.02 * static_cast<double>((i * 37) % 101));
  b.update_priorities(indices, td);
}

struct Case {
  std::string name;
  std::vector<int64_t> shape;
  bool frames = false;
  ReplayConfig cfg;
  int64_t T = 4;
  int64_t max_len = 12;
  int64_t warmup = 20;  // transitions before the first sample
  int64_t steps = 300;
};

ReplayConfig with_device_storage(ReplayConfig c) {
  c.device_storage = true;
  return c;
}

int64_t elems_of(const std::vector<int64_t>& shape) {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

size_t part_bytes(const ReplayBuffer& b, const std::string& name) {
  for (const auto& p : b.resident_parts())
    if (p.first == name) return p.second;
  return 0;
}

// The host buffer and the device-storage one, fed and sampled in step; returns the batches compared.
int64_t run_case(const Case& c, torch::Device storage) {
  ReplayBuffer host(c.cfg, c.shape, c.T, 0.9, 11);
  ReplayBuffer dev(with_device_storage(c.cfg), c.shape, c.T, 0.9, 11, storage);
  Feeder fh(3, elems_of(c.shape), c.frames, c.max_len), fd(3, elems_of(c.shape), c.frames, c.max_len);
  fh.feed(host, c.warmup);
  fd.feed(dev, c.warmup);
  int64_t compared = 0;
  for (int64_t done = c.warmup; done < c.steps; done += 5) {
    const int64_t B = std::min<int64_t>(16, host.size());
    const Batch a = host.sample(B, 0.5, storage), b = dev.sample(B, 0.5, storage);
    REQUIRE(b.obs.device().type() == storage.type());
    require_same(a, b);
    ++compared;
    update(host, a.indices);
    update(dev, b.indices);
    fh.feed(host, 5);
    fd.feed(dev, 5);
  }
  return compared;
}

std::vector<Case> cases() {
  std::vector<Case> out;
  for (bool frames : {false, true})
    for (const char* padding : {"repeat", "zero"})
      for (const char* storage : {"sequence", "last_state"})
        for (int64_t n_step : {1, 3})
          for (const char* sampler : {"prioritized", "uniform"}) {
            Case c;
            c.name = std::string(frames ? "uint8" : "float32") + " " + padding + " " + storage + " n_step " +
                     std::to_string(n_step) + " " + sampler;
            c.shape = frames ? std::vector<int64_t>{2, 3} : std::vector<int64_t>{3};
            c.frames = frames;
            c.cfg.capacity = 37;  // the 300-step stream wraps the ring about eight times
            c.cfg.padding = padding;
            c.cfg.storage = storage;
            c.cfg.n_step = n_step;
            c.cfg.sampler = sampler;
            c.cfg.obs_dtype = frames ? "uint8" : "float32";
            out.push_back(c);
          }
  Case small;  // capacity below T, T 8, zero padding
  small.name = "capacity 5 below T 8, zero padding";
  small.shape = {3};
  small.cfg.capacity = 5;
  small.cfg.padding = "zero";
  small.T = 8;
  small.warmup = 6;
  out.push_back(small);
  Case t1;
  t1.name = "T 1";
  t1.shape = {3};
  t1.cfg.capacity = 16;
  t1.T = 1;
  out.push_back(t1);
  return out;
}

}  // namespace

TEST_CASE("Device storage: ReplayBuffer::sample equals the host path", "[replay][device_storage]") {
  for (const Case& c : cases()) {
    DYNAMIC_SECTION(c.name) { CHECK(run_case(c, torch::kCPU) > 50); }
  }
}

TEST_CASE("Device storage: the first observations outgrow the device copy, which is rebuilt",
          "[replay][device_storage]") {
  // Episodes of 1-2 transitions: about 200 live first observations in a 300-slot ring, so the host's
  // first-observation ring grows (renumbering its rows) and outgrows the device copy's spare rows.
  Case c;
  c.shape = {4};
  c.cfg.capacity = 300;
  c.cfg.n_step = 2;
  c.max_len = 2;
  c.steps = 900;
  ReplayBuffer probe(with_device_storage(c.cfg), c.shape, c.T, 0.9, 11);
  const size_t fresh = part_bytes(probe, "device observation copy");
  Feeder f(3, 4, false, 2);
  f.feed(probe, 900);
  probe.flush_device();
  INFO("device copy " << fresh << " -> " << part_bytes(probe, "device observation copy") << " bytes");
  CHECK(part_bytes(probe, "device observation copy") > fresh);
  CHECK(run_case(c, torch::kCPU) > 100);
}

TEST_CASE("Device storage: noted rows flushed when their list is full equal the host path", "[replay][device_storage]") {
  // 64x64 frames: a flush every 256 noted rows, so 700 transitions before the first sample reach the
  // device copy in full-list flushes, and the rest in the flushes before each sample.
  Case c;
  c.shape = {64, 64};
  c.frames = true;
  c.cfg.capacity = 400;
  c.cfg.obs_dtype = "uint8";
  c.warmup = 700;
  c.steps = 800;
  CHECK(run_case(c, torch::kCPU) == 20);
}

TEST_CASE("Device storage: the device copy is reported as its own resident part", "[replay][device_storage]") {
  ReplayConfig cfg = with_device_storage(ReplayConfig{});
  cfg.capacity = 100;
  ReplayBuffer b(cfg, {25}, 8, 0.9, 1);
  // Ring N+T rows, the zero row and 2 x 16 first-observation rows, 100 bytes each.
  CHECK(part_bytes(b, "device observation copy") == static_cast<size_t>((100 + 8 + 1 + 32) * 100));
  size_t sum = 0;
  for (const auto& p : b.resident_parts()) sum += p.second;
  CHECK(sum == b.resident_bytes());
  ReplayBuffer host(ReplayConfig{}, {25}, 8, 0.9, 1);
  CHECK(part_bytes(host, "device observation copy") == 0);
}

TEST_CASE("Device storage: PopulationBatcher::sample equals the host path", "[replay][device_storage][population]") {
  for (bool frames : {false, true}) {
    for (int threads : {1, 2}) {
      DYNAMIC_SECTION((frames ? "uint8" : "float32") << ", threads " << threads) {
        torch::set_num_threads(threads);
        const std::vector<int64_t> shape = frames ? std::vector<int64_t>{6, 7} : std::vector<int64_t>{25};
        const int64_t P = 3, B = 16, T = 8;
        std::vector<std::unique_ptr<ReplayBuffer>> host, dev;
        std::vector<Feeder> fh, fd;
        std::vector<ReplayBuffer*> ph, pd;
        for (int64_t m = 0; m < P; ++m) {
          ReplayConfig c;
          c.capacity = 150;
          c.sampler = m == 1 ? "uniform" : "prioritized";
          c.padding = m == 2 ? "zero" : "repeat";
          c.n_step = m == 0 ? 3 : 1;
          c.obs_dtype = frames ? "uint8" : "float32";
          const auto seed = static_cast<uint64_t>(m + 1);
          host.push_back(std::make_unique<ReplayBuffer>(c, shape, T, 0.8, seed));
          dev.push_back(std::make_unique<ReplayBuffer>(with_device_storage(c), shape, T, 0.8, seed));
          fh.emplace_back(100 + seed, elems_of(shape), frames, 40);
          fd.emplace_back(100 + seed, elems_of(shape), frames, 40);
          fh.back().feed(*host.back(), 200);
          fd.back().feed(*dev.back(), 200);
          ph.push_back(host.back().get());
          pd.push_back(dev.back().get());
        }
        PopulationBatcher bh, bd;
        for (int round = 0; round < 30; ++round) {
          const Batch a = bh.sample(ph, B, 0.6, torch::kCPU), b = bd.sample(pd, B, 0.6, torch::kCPU);
          REQUIRE(b.obs.sizes() == a.obs.sizes());
          require_same(a, b);
          for (int64_t m = 0; m < P; ++m) {
            const std::vector<int64_t> idx(a.indices.begin() + m * B, a.indices.begin() + (m + 1) * B);
            update(*host[m], idx);
            update(*dev[m], idx);
            fh[m].feed(*host[m], 7);
            fd[m].feed(*dev[m], 7);
          }
        }
        torch::set_num_threads(1);
      }
    }
  }
}

TEST_CASE("Device storage: save/load gives the uninterrupted buffer's samples", "[replay][device_storage][checkpoint]") {
  mdqn::testing::TempDir dir;
  ReplayConfig cfg = with_device_storage(ReplayConfig{});
  cfg.capacity = 60;
  cfg.n_step = 2;
  ReplayBuffer a(cfg, {5}, 4, 0.9, 5);
  Feeder fa(9, 5, false, 15);
  fa.feed(a, 150);  // wrapped, saved mid-episode
  for (int k = 0; k < 5; ++k) update(a, a.sample(16, 0.5).indices);
  const std::string path = (dir.path() / "replay.bin").string();
  a.save(path);
  // b's device copy holds another stream before the load: everything must come from the file.
  ReplayBuffer b(cfg, {5}, 4, 0.9, 999);
  Feeder other(77, 5, false, 3);
  other.feed(b, 120);
  (void)b.sample(8, 0.5);
  b.load(path);
  // A buffer without device storage reads the same file (the format does not change).
  ReplayConfig host_cfg = cfg;
  host_cfg.device_storage = false;
  ReplayBuffer h(host_cfg, {5}, 4, 0.9, 1);
  h.load(path);
  Feeder fb = fa, fh = fa;
  for (int k = 0; k < 20; ++k) {
    const Batch sa = a.sample(16, 0.6), sb = b.sample(16, 0.6), sh = h.sample(16, 0.6);
    require_same(sa, sb);
    require_same(sa, sh);
    update(a, sa.indices);
    update(b, sb.indices);
    update(h, sh.indices);
    fa.feed(a, 3);
    fb.feed(b, 3);
    fh.feed(h, 3);
  }
}

TEST_CASE("Device storage: mixing it in one population names the member", "[replay][device_storage][errors]") {
  ReplayConfig cfg;
  cfg.capacity = 100;
  ReplayBuffer on(with_device_storage(cfg), {3}, 4, 0.9, 0), off(cfg, {3}, 4, 0.9, 1);
  Feeder f1(1, 3, false, 10), f2(2, 3, false, 10);
  f1.feed(on, 50);
  f2.feed(off, 50);
  PopulationBatcher batcher;
  CHECK_THROWS_WITH(batcher.sample({&on, &off}, 8, 0.5, torch::kCPU),
                    Catch::Contains("member 1's buffer has replay.device_storage off, member 0's on"));
  CHECK_THROWS_WITH(batcher.sample({&off, &off, &on}, 8, 0.5, torch::kCPU),
                    Catch::Contains("member 2's buffer has replay.device_storage on, member 0's off"));
  // The host slice of a buffer without device storage cannot take source rows.
  std::vector<int64_t> rows(8 * 4 * 2), idx(8), act(8);
  std::vector<float> cols(24);
  BatchSlice s;
  s.obs_rows = rows.data();
  s.next_rows = rows.data() + 32;
  s.actions = act.data();
  s.rewards = cols.data();
  s.bootstrap = cols.data() + 8;
  s.weights = cols.data() + 16;
  s.indices = idx.data();
  CHECK_THROWS_WITH(off.sample_into(8, 0.5, s), Catch::Contains("source rows need cfg.device_storage"));
}

TEST_CASE("Device storage cuda: batches gathered on the GPU equal the host path", "[replay][device_storage][cuda]") {
  if (!torch::cuda::is_available()) {
    WARN("no CUDA device: skipped");
    return;
  }
  const torch::Device cuda(torch::kCUDA);
  for (const Case& c : cases()) {
    DYNAMIC_SECTION(c.name) { CHECK(run_case(c, cuda) > 50); }
  }
  // A population on the GPU, and a batch asked for on the host from a GPU copy.
  const int64_t P = 3, B = 32, T = 4;
  const std::vector<int64_t> shape = {84, 84};
  std::vector<std::unique_ptr<ReplayBuffer>> host, dev;
  std::vector<ReplayBuffer*> ph, pd;
  for (int64_t m = 0; m < P; ++m) {
    ReplayConfig cfg;
    cfg.capacity = 500;
    cfg.obs_dtype = "uint8";
    host.push_back(std::make_unique<ReplayBuffer>(cfg, shape, T, 0.99, m));
    dev.push_back(std::make_unique<ReplayBuffer>(with_device_storage(cfg), shape, T, 0.99, m, cuda));
    Feeder fh(m, 84 * 84, true, 60), fd(m, 84 * 84, true, 60);
    fh.feed(*host.back(), 800);
    fd.feed(*dev.back(), 800);
    ph.push_back(host.back().get());
    pd.push_back(dev.back().get());
  }
  PopulationBatcher bh, bd;
  for (int round = 0; round < 5; ++round) {
    const Batch a = bh.sample(ph, B, 0.5, cuda), b = bd.sample(pd, B, 0.5, cuda);
    REQUIRE(b.obs.is_cuda());
    require_same(a, b);
  }
  const Batch a = host[0]->sample(B, 0.5), b = dev[0]->sample(B, 0.5, torch::kCPU);
  REQUIRE(b.obs.is_cpu());
  require_same(a, b);
}
