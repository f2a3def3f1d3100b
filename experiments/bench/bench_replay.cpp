// `mdqn bench replay`: add + sample(64) + update_priorities cycles of the full-state-sequence buffer at
// capacity 100 000, for 25-dim float vectors (T = 8, highway) and 84x84 uint8 frames (T = 4, Pong),
// and its resident bytes against the authors' two-copies scheme.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <ctime>
#include <functional>
#include <string>
#include <vector>

#include "experiments/bench/benchmarks.h"
#include "replay/replay_buffer.h"

namespace mdqn::experiments {
namespace {

struct ReplayCase {
  std::string name;
  std::vector<int64_t> shape;
  bool frames;
  int64_t T;
  int64_t episode_len;  // of the synthetic stream used to fill the buffer
  std::string sampler;
};

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Runs `block` (which performs `calls` operations) `reps` times after one warm-up; returns rows in
// microseconds per operation, by wall clock and by this thread's CPU time. On a shared, loaded
// machine the CPU-time row is the better estimate of what an idle machine would show.
std::vector<BenchRow> time_us(const std::string& name, int reps, int64_t calls, const std::function<void()>& block) {
  block();
  std::vector<double> wall, cpu;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = thread_cpu_seconds();
    block();
    cpu.push_back((thread_cpu_seconds() - c0) * 1e6 / static_cast<double>(calls));
    wall.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() /
                   static_cast<double>(calls));
  }
  auto row = [&](const std::string& label, const std::vector<double>& v) {
    return summary_row(name + " [" + label + "]", v, "us");
  };
  return {row("wall", wall), row("thread CPU", cpu)};
}

// A small pool of distinct observations, cycled, so the stream costs nothing to generate.
struct Pool {
  std::vector<std::vector<float>> vecs;
  std::vector<std::vector<uint8_t>> frames;
};

Pool make_pool(const ReplayCase& c, int64_t elems) {
  Pool p;
  replay::Rng rng(7);
  for (int i = 0; i < 32; ++i) {
    if (c.frames) {
      std::vector<uint8_t> f(static_cast<size_t>(elems));
      for (auto& v : f) v = static_cast<uint8_t>(rng.below(256));
      p.frames.push_back(std::move(f));
    } else {
      std::vector<float> v(static_cast<size_t>(elems));
      for (auto& x : v) x = static_cast<float>(rng.uniform01());
      p.vecs.push_back(std::move(v));
    }
  }
  return p;
}

// Feeds one transition of the synthetic stream (episodes of fixed length, truncated at the end).
void step(replay::ReplayBuffer& b, const ReplayCase& c, const Pool& p, int64_t i) {
  const size_t k = static_cast<size_t>(i % 32);
  const bool start = i % c.episode_len == 0, end = i % c.episode_len == c.episode_len - 1;
  if (c.frames) {
    if (start) b.begin_episode_frame(p.frames[(k + 1) % 32]);
    b.add_frame(i % 5, 0.1, p.frames[k], false, end);
  } else {
    if (start) b.begin_episode(p.vecs[(k + 1) % 32]);
    b.add(i % 5, 0.1, p.vecs[k], false, end);
  }
}

BenchReport run_case(const ReplayCase& c, const BenchOptions& o) {
  replay::ReplayConfig cfg;
  cfg.capacity = o.quick ? 10000 : 100000;
  cfg.sampler = c.sampler;
  cfg.obs_dtype = c.frames ? "uint8" : "float32";
  int64_t elems = 1;
  for (int64_t d : c.shape) elems *= d;
  const int64_t obs_bytes = elems * (c.frames ? 1 : 4);
  replay::ReplayBuffer b(cfg, c.shape, c.T, 0.99, 1);
  const Pool pool = make_pool(c, elems);
  int64_t i = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (; i < cfg.capacity + 1000; ++i) step(b, c, pool, i);  // full, and wrapped
  const double fill_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const int64_t batch = 64, cycles = o.quick ? 200 : 1000;
  std::vector<double> td(static_cast<size_t>(batch));
  replay::Rng rng(3);
  auto cycle = [&] {
    step(b, c, pool, i++);
    const replay::Batch s = b.sample(batch, 0.5);
    for (auto& v : td) v = rng.uniform01() * 2.0;
    b.update_priorities(s.indices, td);
  };
  const int reps = o.quick ? 3 : std::max(5, repeats_or(o, 20) / 2);
  const auto cycle_rows = time_us("add + sample(64) + update_priorities", reps, cycles, [&] {
    for (int64_t k = 0; k < cycles; ++k) cycle();
  });
  const auto sample_rows = time_us("sample(64) alone", reps, cycles, [&] {
    for (int64_t k = 0; k < cycles; ++k) (void)b.sample(batch, 0.5);
  });

  BenchReport r;
  r.title = "replay: " + c.name + " (" + c.sampler + ", capacity " + std::to_string(cfg.capacity) +
            ", T=" + std::to_string(c.T) + ", batch 64)";
  r.notes.push_back("synthetic stream: episodes of " + std::to_string(c.episode_len) + " steps; filled in " +
                    std::to_string(fill_s).substr(0, 5) + " s");
  r.notes.push_back("cycles per repeat: " + std::to_string(cycles) + "; sampled rows assembled on the CPU");
  for (const auto& rows : {cycle_rows, sample_rows}) r.rows.insert(r.rows.end(), rows.begin(), rows.end());
  const double mb = 1.0 / (1024.0 * 1024.0);
  const double resident = static_cast<double>(b.resident_bytes());
  const double once = static_cast<double>(cfg.capacity) * static_cast<double>(obs_bytes);
  const double naive = static_cast<double>(replay::naive_sequence_bytes(cfg.capacity, obs_bytes, c.T));
  r.rows.push_back({"resident bytes (everything the buffer holds)", resident * mb, resident * mb, resident * mb,
                    "MiB", 1});
  // Per component, from each container's capacity (ReplayBuffer::resident_parts sums to the row above).
  for (const auto& part : b.resident_parts()) {
    const double per = static_cast<double>(part.second) / static_cast<double>(cfg.capacity);
    r.rows.push_back({"  " + part.first + ", per transition", per, per, per, "B", 1});
  }
  r.rows.push_back({"N x obs_bytes", once * mb, once * mb, once * mb, "MiB", 1});
  r.rows.push_back({"naive two-copies scheme (2 T obs per transition)", naive * mb, naive * mb, naive * mb, "MiB", 1});
  if (!c.frames) {
    r.ratios.push_back({"cycle (wall)", cycle_rows[0].median, "< 50 us", cycle_rows[0].median < 50.0, " us"});
    r.ratios.push_back({"cycle (thread CPU)", cycle_rows[1].median, "< 50 us", cycle_rows[1].median < 50.0, " us"});
  }
  r.ratios.push_back({"resident / (N x obs_bytes)", resident / once, "<= 1.1", resident / once <= 1.1});
  r.ratios.push_back({"naive / resident", naive / resident, "", true});
  return r;
}

}  // namespace

std::vector<BenchReport> bench_replay(const BenchOptions& o) {
  const std::vector<ReplayCase> cases = {
      {"25-dim float32 vectors", {25}, false, 8, 30, "prioritized"},
      {"25-dim float32 vectors", {25}, false, 8, 30, "uniform"},
      {"84x84 uint8 frames", {84, 84}, true, 4, 800, "prioritized"},
  };
  std::vector<BenchReport> out;
  for (const auto& c : cases) out.push_back(run_case(c, o));
  return out;
}

}  // namespace mdqn::experiments
