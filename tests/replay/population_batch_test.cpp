// PopulationBatcher: member m's slice of a population batch is exactly what member m's own buffer
// samples alone (rows, indices, weights), whatever the thread count; the members' replay memory stays
// within 1.15 x P x N x obs_bytes; bad input names the member.
#include "replay/population_batch.h"

#include <catch2/catch.hpp>
#include <torch/torch.h>

#include <memory>
#include <vector>

namespace {

using mdqn::replay::Batch;
using mdqn::replay::PopulationBatcher;
using mdqn::replay::ReplayBuffer;
using mdqn::replay::ReplayConfig;

// A buffer of highway-shaped (25 floats) observations, filled with `steps` transitions of 30-step
// episodes whose values depend on the seed.
std::unique_ptr<ReplayBuffer> filled(const ReplayConfig& cfg, uint64_t seed, int64_t steps) {
  auto b = std::make_unique<ReplayBuffer>(cfg, std::vector<int64_t>{25}, 8, 0.8, seed);
  std::vector<float> obs(25);
  auto fill = [&](int64_t t) {
    for (size_t i = 0; i < obs.size(); ++i) obs[i] = static_cast<float>(seed * 1000 + t * 25 + i) * 1e-3f;
  };
  fill(0);
  b->begin_episode(obs);
  for (int64_t t = 1; t <= steps; ++t) {
    fill(t);
    const bool end = t % 30 == 0;
    b->add(t % 5, 0.1 * (t % 7), obs, end, false);
    if (end) b->begin_episode(obs);
  }
  return b;
}

}  // namespace

TEST_CASE("PopulationBatcher: each member's slice is its buffer's own sample", "[replay][population]") {
  ReplayConfig per, uniform;
  per.capacity = uniform.capacity = 500;
  uniform.sampler = "uniform";
  const int64_t P = 4, B = 16;
  for (int threads : {1, 2}) {
    INFO("threads " << threads);
    torch::set_num_threads(threads);
    std::vector<std::unique_ptr<ReplayBuffer>> pop, alone;
    std::vector<ReplayBuffer*> ptrs;
    for (int64_t m = 0; m < P; ++m) {
      const ReplayConfig& c = m == 2 ? uniform : per;
      pop.push_back(filled(c, static_cast<uint64_t>(m), 700));
      alone.push_back(filled(c, static_cast<uint64_t>(m), 700));
      ptrs.push_back(pop.back().get());
    }
    PopulationBatcher batcher;
    for (int round = 0; round < 3; ++round) {
      const Batch b = batcher.sample(ptrs, B, 0.5, torch::kCPU);
      REQUIRE(b.obs.sizes() == torch::IntArrayRef({P, B, 8, 25}));
      REQUIRE(b.actions.sizes() == torch::IntArrayRef({P, B}));
      REQUIRE(b.indices.size() == static_cast<size_t>(P * B));
      for (int64_t m = 0; m < P; ++m) {
        const Batch s = alone[m]->sample(B, 0.5);
        CHECK(torch::equal(b.obs[m], s.obs));
        CHECK(torch::equal(b.next_obs[m], s.next_obs));
        CHECK(torch::equal(b.actions[m], s.actions));
        CHECK(torch::equal(b.rewards[m], s.rewards));
        CHECK(torch::equal(b.bootstrap[m], s.bootstrap));
        CHECK(torch::equal(b.weights[m], s.weights));
        CHECK(std::vector<int64_t>(b.indices.begin() + m * B, b.indices.begin() + (m + 1) * B) == s.indices);
      }
    }
  }
  torch::set_num_threads(1);
}

TEST_CASE("PopulationBatcher: the members' replay memory is within 1.15 x P x N x obs_bytes", "[replay][population]") {
  // Highway's shapes (25 floats, T = 8, N = 10000) for P = 15 members: each observation is stored
  // once; the rest (rewards, actions, flags, first observations, sum tree) stays under 15%. The
  // batch blocks belong to the batcher, one (P, B) batch whatever N is, and are reported apart.
  ReplayConfig cfg;
  const int64_t P = 15, N = cfg.capacity, B = 64;
  std::vector<std::unique_ptr<ReplayBuffer>> pop;
  std::vector<ReplayBuffer*> ptrs;
  for (int64_t m = 0; m < P; ++m) {
    pop.push_back(filled(cfg, static_cast<uint64_t>(m), 2 * N));
    ptrs.push_back(pop.back().get());
  }
  PopulationBatcher batcher;
  const Batch b = batcher.sample(ptrs, B, 0.5, torch::kCPU);
  size_t members = 0;
  for (const auto& r : pop) members += r->resident_bytes();
  const double budget = static_cast<double>(P * N * 25 * 4);
  const double ratio = static_cast<double>(members) / budget;
  const double with_batch = static_cast<double>(members + batcher.bytes()) / budget;
  INFO("members' replay / (P N obs_bytes) = " << ratio << "; with the batch blocks " << with_batch);
  CHECK(ratio <= 1.15);
  CHECK(batcher.bytes() == static_cast<size_t>(2 * P * B * 8 * 25 * 4 + 3 * P * B * 4 + P * B * 8));
}

TEST_CASE("PopulationBatcher: bad input names the member", "[replay][population]") {
  ReplayConfig cfg;
  cfg.capacity = 100;
  auto a = filled(cfg, 0, 80), small = filled(cfg, 1, 10);
  PopulationBatcher batcher;
  CHECK_THROWS_WITH(batcher.sample({a.get(), small.get()}, 16, 0.5, torch::kCPU),
                    Catch::Contains("member 1 holds 10 sampleable transitions, fewer than batch_size 16"));
  ReplayBuffer other(cfg, {24}, 8, 0.8, 0);
  CHECK_THROWS_WITH(batcher.sample({a.get(), &other}, 16, 0.5, torch::kCPU), Catch::Contains("member 1's buffer differs"));
  CHECK_THROWS_WITH(batcher.sample({}, 16, 0.5, torch::kCPU), Catch::Contains("no member buffers"));
}
