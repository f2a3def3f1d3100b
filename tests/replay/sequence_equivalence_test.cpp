// ReplayBuffer (each observation stored once) against the authors' scheme (two T x obs copies per
// transition) on random episode streams that wrap the ring many times.
#include <cstring>
#include <vector>

#include "tests/support/catch_torch.h"

#include "replay/replay_buffer.h"
#include "tests/replay/naive_replay.h"

using namespace mdqn::replay;
using mdqn::testing::NaiveReplay;
using mdqn::testing::NaiveRow;

namespace {

struct Scenario {
  const char* name;
  int64_t capacity, T, n_step;
  bool zero_padding, last_state, bootstrap_truncated;
};

std::vector<float> row_of(const torch::Tensor& t, int64_t b) {
  const torch::Tensor r = t[b].contiguous();
  return std::vector<float>(r.data_ptr<float>(), r.data_ptr<float>() + r.numel());
}

// Compares every sampleable slot with the naive scheme's copy; returns the number compared.
int64_t compare_all(const ReplayBuffer& b, const NaiveReplay& naive, const Scenario& sc, double gamma) {
  const int64_t G = naive.added();
  const int64_t N = sc.capacity;
  std::vector<int64_t> slots;
  std::vector<NaiveRow> expected;
  for (int64_t g = std::max<int64_t>(0, G - N); g < G; ++g) {
    bool complete = false;
    NaiveRow row = naive.row(g, sc.n_step, gamma, sc.bootstrap_truncated, &complete);
    REQUIRE(b.sampler().is_ready(g % N) == complete);
    if (!complete) continue;
    slots.push_back(g % N);
    expected.push_back(std::move(row));
  }
  if (slots.empty()) return 0;
  const Batch batch = b.gather(slots);
  for (size_t j = 0; j < slots.size(); ++j) {
    INFO("slot " << slots[j] << " of " << G << " added");
    REQUIRE(row_of(batch.obs, j) == expected[j].state);
    REQUIRE(row_of(batch.next_obs, j) == expected[j].next_state);
    REQUIRE(batch.actions[j].item<int64_t>() == expected[j].action);
    REQUIRE(batch.rewards[j].item<float>() == Approx(expected[j].ret).epsilon(1e-5));
    REQUIRE(batch.bootstrap[j].item<float>() == Approx(expected[j].bootstrap).epsilon(1e-6));
  }
  return static_cast<int64_t>(slots.size());
}

}  // namespace

TEST_CASE("ReplayBuffer: sequences equal the naive two-copies scheme on random episode streams",
          "[replay][buffer][equivalence]") {
  const Scenario scenarios[] = {
      {"T4 repeat", 37, 4, 1, false, false, false},
      {"T8 zero, capacity below T", 5, 8, 1, true, false, true},
      {"T1", 16, 1, 1, false, false, false},
      {"T3 n-step 3", 29, 3, 3, false, false, true},
      {"T5 n-step 4 zero", 23, 5, 4, true, false, false},
      {"last_state T4", 19, 4, 1, false, true, false},
      {"last_state n-step 2", 19, 4, 2, false, true, true},
  };
  const int64_t dim = 3;
  const double gamma = 0.9;
  for (const Scenario& sc : scenarios) {
    DYNAMIC_SECTION(sc.name) {
      ReplayConfig cfg;
      cfg.capacity = sc.capacity;
      cfg.sampler = "uniform";
      cfg.padding = sc.zero_padding ? "zero" : "repeat";
      cfg.storage = sc.last_state ? "last_state" : "sequence";
      cfg.n_step = sc.n_step;
      cfg.bootstrap_truncated = sc.bootstrap_truncated;
      ReplayBuffer b(cfg, {dim}, sc.T, gamma, 7);
      NaiveReplay naive(dim, sc.T, sc.zero_padding, sc.last_state);
      Rng rng(12345);
      float counter = 0;
      auto obs = [&] {
        std::vector<float> o(dim);
        for (auto& v : o) v = (counter += 1.f) + float(rng.uniform01());
        return o;
      };
      int64_t compared = 0;
      for (int episode = 0; episode < 60; ++episode) {
        const auto o0 = obs();
        b.begin_episode(o0);
        naive.begin_episode(o0);
        // Lengths 1..25 (some longer than the ring); end by termination, truncation, or a bare reset.
        const auto len = static_cast<int64_t>(1 + rng.below(25));
        const auto ending = rng.below(3);
        for (int64_t t = 0; t < len; ++t) {
          const bool last = t + 1 == len;
          const bool term = last && ending == 0, trunc = last && ending == 1;
          const auto a = static_cast<int64_t>(rng.below(5));
          const double r = rng.uniform01() * 2.0 - 1.0;
          const auto o1 = obs();
          b.add(a, r, o1, term, trunc);
          naive.add(a, r, o1, term, trunc);
          if (rng.below(4) == 0) compared += compare_all(b, naive, sc, gamma);
        }
        compared += compare_all(b, naive, sc, gamma);
      }
      CHECK(compared > 500);
    }
  }
}

TEST_CASE("ReplayBuffer: memory is about 1/(2T) of the naive scheme", "[replay][buffer][memory]") {
  ReplayConfig cfg;
  cfg.capacity = 20000;
  cfg.obs_dtype = "uint8";
  const int64_t T = 4, obs_bytes = 84 * 84;
  ReplayBuffer b(cfg, {84, 84}, T, 0.99, 1);
  std::vector<uint8_t> frame(obs_bytes, 1);
  for (int episode = 0; episode < 40; ++episode) {
    b.begin_episode_frame(frame);
    for (int t = 0; t < 500; ++t) b.add_frame(0, 0.0, frame, false, t == 499);
  }
  const double stored = double(cfg.capacity) * double(obs_bytes);
  const double resident = double(b.resident_bytes());
  CHECK(resident <= 1.1 * stored);
  CHECK(resident <= 1.1 * double(naive_sequence_bytes(cfg.capacity, obs_bytes, T)) / (2 * T));
}
