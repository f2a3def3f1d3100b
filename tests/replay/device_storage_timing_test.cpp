// Timing of PopulationBatcher::sample with and without replay.device_storage: on the CPU at highway's
// shapes (P 4, 25 floats, T 8, B 64, N 10000), and on a GPU at Pong's (P 20, 84x84 uint8 frames,
// T 4, B 32; "[device_storage_timing_cuda]", N 5000 to keep the fill short). Hidden ([.]): run by tag,
// `mdqn_replay_tests "[device_storage_timing]"` (MDQN_TIMING_REPS calls per median, default 200;
// MDQN_TIMING_CPU=1 for process CPU time instead of wall time, steadier on a loaded machine with
// OMP_NUM_THREADS=1); it prints medians and checks only that both paths give the same batch.
#include "tests/support/catch_torch.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <memory>
#include <vector>

#include "replay/population_batch.h"
#include "tests/support/median_timing.h"

using mdqn::testing::median_us;

namespace {

using mdqn::replay::Batch;
using mdqn::replay::PopulationBatcher;
using mdqn::replay::ReplayBuffer;
using mdqn::replay::ReplayConfig;

// Highway-shaped members filled past capacity with 30-step episodes.
std::vector<std::unique_ptr<ReplayBuffer>> population(bool device_storage, int64_t P) {
  std::vector<std::unique_ptr<ReplayBuffer>> pop;
  for (int64_t m = 0; m < P; ++m) {
    ReplayConfig cfg;
    cfg.device_storage = device_storage;
    auto b = std::make_unique<ReplayBuffer>(cfg, std::vector<int64_t>{25}, 8, 0.8, static_cast<uint64_t>(m));
    std::vector<float> obs(25);
    for (int64_t t = 0; t <= 2 * cfg.capacity; ++t) {
      for (size_t i = 0; i < obs.size(); ++i) obs[i] = static_cast<float>((m * 7919 + t * 25 + static_cast<int64_t>(i)) % 1000) * 1e-3f;
      if (t % 30 == 0) {
        b->begin_episode(obs);
        continue;
      }
      b->add(t % 5, 0.1, obs, false, t % 30 == 29);
    }
    pop.push_back(std::move(b));
  }
  return pop;
}

// Pong-shaped members on the GPU: 84x84 frames filled past capacity with 200-step episodes.
std::vector<std::unique_ptr<ReplayBuffer>> frame_population(bool device_storage, int64_t P, int64_t N) {
  std::vector<std::unique_ptr<ReplayBuffer>> pop;
  std::vector<uint8_t> frame(84 * 84);
  for (int64_t m = 0; m < P; ++m) {
    ReplayConfig cfg;
    cfg.capacity = N;
    cfg.obs_dtype = "uint8";
    cfg.device_storage = device_storage;
    auto b = std::make_unique<ReplayBuffer>(cfg, std::vector<int64_t>{84, 84}, 4, 0.99, static_cast<uint64_t>(m),
                                            torch::Device(torch::kCUDA));
    for (int64_t t = 0; t <= N + N / 2; ++t) {
      for (size_t i = 0; i < frame.size(); i += 64) frame[i] = static_cast<uint8_t>(m + t + static_cast<int64_t>(i));
      if (t % 200 == 0) {
        b->begin_episode_frame(frame);
        continue;
      }
      b->add_frame(t % 6, 0.1, frame, false, t % 200 == 199);
    }
    pop.push_back(std::move(b));
  }
  return pop;
}

}  // namespace

TEST_CASE("PopulationBatcher::sample timing on a GPU, host path vs device storage", "[.][device_storage_timing_cuda]") {
  if (!torch::cuda::is_available()) {
    WARN("no CUDA device: skipped");
    return;
  }
  const int64_t P = 20, B = 32, N = 5000;
  const torch::Device cuda(torch::kCUDA);
  auto host = frame_population(false, P, N), dev = frame_population(true, P, N);
  std::vector<ReplayBuffer*> ph, pd;
  for (auto& b : host) ph.push_back(b.get());
  for (auto& b : dev) pd.push_back(b.get());
  PopulationBatcher bh, bd;
  {
    const Batch a = bh.sample(ph, B, 0.5, cuda), b = bd.sample(pd, B, 0.5, cuda);
    REQUIRE(torch::equal(a.obs.cpu(), b.obs.cpu()));
    REQUIRE(torch::equal(a.next_obs.cpu(), b.next_obs.cpu()));
  }
  const char* env = std::getenv("MDQN_TIMING_REPS");
  const int reps = env ? std::max(1, std::atoi(env)) : 200;
  std::vector<uint8_t> frame(84 * 84, 7);
  int64_t t = 0;
  // One env step per member (train_freq 1), then the sample, until the batch is on the device.
  auto cycle = [&](PopulationBatcher& batcher, std::vector<ReplayBuffer*>& pop) {
    ++t;
    for (ReplayBuffer* b : pop) b->add_frame(t % 6, 0.1, frame, false, false);
    const Batch batch = batcher.sample(pop, B, 0.5, cuda);
    torch::cuda::synchronize();
  };
  for (int round = 0; round < 3; ++round) {
    const double sh = median_us([&] { (void)bh.sample(ph, B, 0.5, cuda); torch::cuda::synchronize(); }, reps);
    const double sd = median_us([&] { (void)bd.sample(pd, B, 0.5, cuda); torch::cuda::synchronize(); }, reps);
    const double ch = median_us([&] { cycle(bh, ph); }, reps);
    const double cd = median_us([&] { cycle(bd, pd); }, reps);
    std::printf("round %d: sample host path %.1f us, device storage %.1f us; P adds + sample: %.1f us, %.1f us\n",
                round, sh, sd, ch, cd);
  }
}

TEST_CASE("PopulationBatcher::sample timing, host path vs device storage on the CPU", "[.][device_storage_timing]") {
  const int64_t P = 4, B = 64;
  auto host = population(false, P), dev = population(true, P);
  std::vector<ReplayBuffer*> ph, pd;
  for (auto& b : host) ph.push_back(b.get());
  for (auto& b : dev) pd.push_back(b.get());
  PopulationBatcher bh, bd;
  {
    const Batch a = bh.sample(ph, B, 0.5, torch::kCPU), b = bd.sample(pd, B, 0.5, torch::kCPU);
    REQUIRE(torch::equal(a.obs, b.obs));
    REQUIRE(torch::equal(a.next_obs, b.next_obs));
  }
  const char* env = std::getenv("MDQN_TIMING_REPS");
  const int reps = env ? std::max(1, std::atoi(env)) : 200;
  // Interleaved rounds, so that load on the machine hits both alike.
  for (int round = 0; round < 3; ++round) {
    const double th = median_us([&] { (void)bh.sample(ph, B, 0.5, torch::kCPU); }, reps);
    const double td = median_us([&] { (void)bd.sample(pd, B, 0.5, torch::kCPU); }, reps);
    std::printf("round %d: host path %.1f us, device storage (CPU) %.1f us, ratio %.2f\n", round, th, td, td / th);
  }
}
