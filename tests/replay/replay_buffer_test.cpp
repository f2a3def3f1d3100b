#include "replay/replay_buffer.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <catch2/catch.hpp>

using namespace mdqn::replay;

namespace {

std::vector<float> ob(float v) { return {v, -v}; }

// Values of sequence (T, 2) row `b` of a batch tensor, first component only.
std::vector<float> firsts(const torch::Tensor& seq, int64_t b) {
  std::vector<float> out;
  for (int64_t p = 0; p < seq.size(1); ++p) out.push_back(seq[b][p][0].item<float>());
  return out;
}

ReplayConfig uniform_cfg(int64_t capacity) {
  ReplayConfig c;
  c.capacity = capacity;
  c.sampler = "uniform";
  return c;
}

}  // namespace

TEST_CASE("ReplayBuffer: batches have the documented shapes and dtypes", "[replay][buffer]") {
  ReplayConfig cfg;
  cfg.capacity = 50;
  ReplayBuffer b(cfg, {2}, 4, 0.9, 1);
  b.begin_episode(ob(0));
  for (int i = 1; i <= 10; ++i) b.add(i % 3, 0.5, ob(float(i)), false, false);
  CHECK(b.size() == 10);
  const Batch batch = b.sample(8, 0.4);
  CHECK(batch.obs.sizes() == torch::IntArrayRef({8, 4, 2}));
  CHECK(batch.next_obs.sizes() == torch::IntArrayRef({8, 4, 2}));
  CHECK(batch.obs.dtype() == torch::kFloat32);
  CHECK(batch.actions.dtype() == torch::kInt64);
  CHECK(batch.rewards.dtype() == torch::kFloat32);
  CHECK(batch.bootstrap.dtype() == torch::kFloat32);
  CHECK(batch.weights.dtype() == torch::kFloat32);
  CHECK(batch.indices.size() == 8);
  CHECK(batch.weights.max().item<float>() == Approx(1.0f));
}

TEST_CASE("random_batch: the documented shapes, dtypes and ranges", "[replay][buffer]") {
  torch::manual_seed(4);
  const mdqn::replay::Batch b = mdqn::replay::random_batch(16, 8, {5, 5}, 3, torch::kCPU);
  CHECK(b.obs.sizes() == std::vector<int64_t>{16, 8, 5, 5});
  CHECK(b.next_obs.sizes() == b.obs.sizes());
  CHECK(b.actions.scalar_type() == torch::kInt64);
  CHECK(b.actions.min().item<int64_t>() >= 0);
  CHECK(b.actions.max().item<int64_t>() < 3);
  CHECK(b.rewards.sizes() == std::vector<int64_t>{16});
  CHECK(torch::all(b.bootstrap == 0.8f).item<bool>());
  CHECK(b.weights.min().item<double>() >= 0.5);
  CHECK(b.weights.max().item<double>() < 1.0);
  CHECK(b.indices.empty());
}

TEST_CASE("ReplayBuffer: sequences are padded at episode starts by repeating o_0 or with zeros", "[replay][buffer]") {
  for (const char* padding : {"repeat", "zero"}) {
    DYNAMIC_SECTION(padding) {
      ReplayConfig cfg = uniform_cfg(10);
      cfg.padding = padding;
      ReplayBuffer b(cfg, {2}, 4, 0.9, 1);
      b.begin_episode(ob(10));
      b.add(0, 1.0, ob(11), false, false);  // slot 0: s_0 -> s_1
      b.add(1, 1.0, ob(12), false, false);  // slot 1: s_1 -> s_2
      const Batch batch = b.gather({0, 1});
      const float pad = std::string(padding) == "repeat" ? 10.f : 0.f;
      CHECK(firsts(batch.obs, 0) == std::vector<float>{pad, pad, pad, 10});
      CHECK(firsts(batch.next_obs, 0) == std::vector<float>{pad, pad, 10, 11});
      CHECK(firsts(batch.next_obs, 1) == std::vector<float>{pad, 10, 11, 12});
      CHECK(batch.obs[0][3][1].item<float>() == -10.f);
    }
  }
}

TEST_CASE("ReplayBuffer: terminated never bootstraps, truncated only when configured", "[replay][buffer]") {
  for (bool boot_trunc : {false, true}) {
    DYNAMIC_SECTION("bootstrap_truncated " << boot_trunc) {
      ReplayConfig cfg = uniform_cfg(10);
      cfg.bootstrap_truncated = boot_trunc;
      ReplayBuffer b(cfg, {2}, 2, 0.5, 1);
      b.begin_episode(ob(0));
      b.add(0, 1.0, ob(1), false, false);  // slot 0
      b.add(1, 2.0, ob(2), true, false);   // slot 1: terminated
      b.begin_episode(ob(5));
      b.add(2, 3.0, ob(6), false, true);  // slot 2: truncated
      const Batch batch = b.gather({0, 1, 2});
      CHECK(batch.bootstrap[0].item<float>() == Approx(0.5));
      CHECK(batch.bootstrap[1].item<float>() == 0.f);
      CHECK(batch.bootstrap[2].item<float>() == Approx(boot_trunc ? 0.5 : 0.0));
      CHECK(batch.rewards[2].item<float>() == 3.f);
      CHECK(batch.actions[2].item<int64_t>() == 2);
      // The second episode never sees the first one.
      CHECK(firsts(batch.obs, 2) == std::vector<float>{5, 5});
      CHECK(firsts(batch.next_obs, 2) == std::vector<float>{5, 6});
    }
  }
}

TEST_CASE("ReplayBuffer: n-step returns stop at episode ends", "[replay][buffer]") {
  ReplayConfig cfg = uniform_cfg(10);
  cfg.n_step = 2;
  cfg.bootstrap_truncated = true;
  ReplayBuffer b(cfg, {2}, 2, 0.5, 1);
  b.begin_episode(ob(0));
  b.add(0, 1.0, ob(1), false, false);
  CHECK(b.size() == 0);  // its second reward is not known yet
  b.add(0, 2.0, ob(2), false, false);
  CHECK(b.size() == 1);
  b.add(0, 4.0, ob(3), false, true);  // truncated: all pending become ready
  CHECK(b.size() == 3);
  const Batch batch = b.gather({0, 1, 2});
  CHECK(batch.rewards[0].item<float>() == Approx(1.0 + 0.5 * 2.0));
  CHECK(batch.bootstrap[0].item<float>() == Approx(0.25));
  CHECK(firsts(batch.next_obs, 0) == std::vector<float>{1, 2});  // s_{t+2}
  CHECK(batch.rewards[1].item<float>() == Approx(2.0 + 0.5 * 4.0));
  CHECK(batch.bootstrap[1].item<float>() == Approx(0.25));
  CHECK(batch.rewards[2].item<float>() == Approx(4.0));
  CHECK(batch.bootstrap[2].item<float>() == Approx(0.5));  // k = 1 at the end
  CHECK(firsts(batch.next_obs, 2) == std::vector<float>{2, 3});
}

TEST_CASE("ReplayBuffer: an episode cut by begin_episode is closed as truncated", "[replay][buffer]") {
  ReplayConfig cfg = uniform_cfg(10);
  ReplayBuffer b(cfg, {2}, 2, 0.5, 1);
  b.begin_episode(ob(0));
  b.add(0, 1.0, ob(1), false, false);
  CHECK(b.gather({0}).bootstrap[0].item<float>() == Approx(0.5));
  b.begin_episode(ob(7));  // reset without a flag: the authors' rule treats the cut as terminal
  CHECK(b.gather({0}).bootstrap[0].item<float>() == 0.f);
  b.begin_episode(ob(8));  // an empty episode is restarted in place
  b.add(0, 1.0, ob(9), false, false);
  CHECK(firsts(b.gather({1}).obs, 0) == std::vector<float>{8, 8});
}

TEST_CASE("ReplayBuffer: wrap-around keeps sequences of episodes crossing the cursor intact", "[replay][buffer]") {
  ReplayBuffer b(uniform_cfg(5), {2}, 3, 0.9, 1);
  b.begin_episode(ob(0));
  for (int i = 1; i <= 12; ++i) b.add(0, double(i), ob(float(i)), false, false);
  // Transitions 7..11 survive in slots 2,3,4,0,1; the oldest (t = 7, slot 2) reaches back to o_5,
  // which belongs to a transition evicted long ago.
  CHECK(b.stored() == 5);
  const Batch batch = b.gather({2, 3, 4, 0, 1});
  for (int64_t j = 0; j < 5; ++j) {
    const float t = float(7 + j);
    CHECK(firsts(batch.obs, j) == std::vector<float>{t - 2, t - 1, t});
    CHECK(firsts(batch.next_obs, j) == std::vector<float>{t - 1, t, t + 1});
    CHECK(batch.rewards[j].item<float>() == t + 1);
  }
  // A new episode right at the cursor: its first transition overwrites slot 2.
  b.begin_episode(ob(100));
  b.add(0, 0.0, ob(101), true, false);
  const Batch after = b.gather({2, 3});
  CHECK(firsts(after.obs, 0) == std::vector<float>{100, 100, 100});
  CHECK(firsts(after.obs, 1) == std::vector<float>{6, 7, 8});
}

TEST_CASE("ReplayBuffer: last_state presents o_t repeated T times", "[replay][buffer]") {
  ReplayConfig cfg = uniform_cfg(8);
  cfg.storage = "last_state";
  ReplayBuffer b(cfg, {2}, 4, 0.9, 1);
  b.begin_episode(ob(0));
  for (int i = 1; i <= 11; ++i) b.add(0, 0.0, ob(float(i)), false, false);
  for (int64_t s = 0; s < 8; ++s) {
    const Batch batch = b.gather({s});
    const float t = float(s < 3 ? s + 8 : s);
    CHECK(firsts(batch.obs, 0) == std::vector<float>(4, t));
    CHECK(firsts(batch.next_obs, 0) == std::vector<float>(4, t + 1));
  }
}

TEST_CASE("ReplayBuffer: uint8 frame storage keeps bytes and returns uint8 batches", "[replay][buffer]") {
  ReplayConfig cfg = uniform_cfg(6);
  cfg.obs_dtype = "uint8";
  ReplayBuffer b(cfg, {3, 4}, 2, 0.99, 1);
  std::vector<uint8_t> f0(12, 7), f1(12);
  for (int i = 0; i < 12; ++i) f1[i] = uint8_t(250 + i % 6);
  b.begin_episode_frame(f0);
  b.add_frame(1, 1.0, f1, false, false);
  std::vector<float> f2(12, 255.f);
  b.add(2, 1.0, f2, false, false);  // float path, converted
  const Batch batch = b.gather({0, 1});
  CHECK(batch.obs.dtype() == torch::kUInt8);
  CHECK(batch.obs.sizes() == torch::IntArrayRef({2, 2, 3, 4}));
  CHECK(batch.obs[0][1][0][0].item<uint8_t>() == 7);
  CHECK(batch.next_obs[0][1][1][1].item<uint8_t>() == 255);
  CHECK(batch.next_obs[1][1][2][3].item<uint8_t>() == 255);
  CHECK_THROWS_WITH(b.add(0, 0.0, std::vector<float>(12, 256.f), false, false), Catch::Contains("[0, 255]"));
  ReplayBuffer fb(uniform_cfg(6), {3, 4}, 2, 0.99, 1);
  CHECK_THROWS_WITH(fb.begin_episode_frame(f0), Catch::Contains("obs_dtype 'uint8'"));
}

TEST_CASE("ReplayBuffer: bad input gets errors naming the argument", "[replay][buffer][errors]") {
  ReplayConfig cfg;
  cfg.capacity = 0;
  CHECK_THROWS_WITH(ReplayBuffer(cfg, {2}, 4, 0.9, 1), Catch::Contains("cfg.capacity: expected an integer in [1, ") && Catch::Contains("got 0"));
  cfg.capacity = 10;
  CHECK_THROWS_WITH(ReplayBuffer(cfg, {2}, 0, 0.9, 1), Catch::Contains("sequence_length must be >= 1, got 0"));
  CHECK_THROWS_WITH(ReplayBuffer(cfg, {2, 0}, 4, 0.9, 1), Catch::Contains("obs_shape"));
  CHECK_THROWS_WITH(ReplayBuffer(cfg, {2}, 4, 1.5, 1), Catch::Contains("gamma"));
  cfg.n_step = 11;
  CHECK_THROWS_WITH(ReplayBuffer(cfg, {2}, 4, 0.9, 1), Catch::Contains("n_step"));
  cfg.n_step = 1;
  cfg.sampler = "rank";
  CHECK_THROWS_WITH(ReplayBuffer(cfg, {2}, 4, 0.9, 1), Catch::Contains("cfg.sampler") && Catch::Contains("'rank'"));
  cfg.sampler = "prioritized";
  cfg.priority_eps = std::numeric_limits<double>::infinity();
  CHECK_THROWS_WITH(ReplayBuffer(cfg, {2}, 4, 0.9, 1), Catch::Contains("cfg.priority_eps: expected a finite number"));
  cfg.priority_eps = 1e-6;

  ReplayBuffer b(cfg, {2}, 4, 0.9, 1);
  CHECK_THROWS_WITH(b.add(0, 1.0, ob(1), false, false), Catch::Contains("begin_episode"));
  CHECK_THROWS_WITH(b.begin_episode({1.f, 2.f, 3.f}),
                    Catch::Contains("must have 2 values") && Catch::Contains("got 3"));
  b.begin_episode(ob(0));
  CHECK_THROWS_WITH(b.add(0, 1.0, {1.f}, false, false), Catch::Contains("must have 2 values"));
  CHECK_THROWS_WITH(b.add(-1, 1.0, ob(1), false, false), Catch::Contains("action"));
  CHECK_THROWS_WITH(b.add(0, std::nan(""), ob(1), false, false), Catch::Contains("reward"));
  for (int i = 1; i <= 3; ++i) b.add(0, 1.0, ob(float(i)), false, false);
  CHECK_THROWS_WITH(b.sample(4, 0.4),
                    Catch::Contains("batch_size") && Catch::Contains("(3)") && Catch::Contains("got 4"));
  CHECK_THROWS_WITH(b.sample(0, 0.4), Catch::Contains("batch_size must be >= 1"));
  CHECK_THROWS_WITH(b.sample(2, 1.5), Catch::Contains("beta"));
  CHECK_THROWS_WITH(b.gather({7}), Catch::Contains("gather: index"));

  // NaN / inf / negative priorities are refused before anything is written.
  const auto& per = dynamic_cast<const PrioritizedSampler&>(b.sampler());
  b.update_priorities({0, 1}, {0.5, 2.0});
  const double total = per.total();
  for (double bad : {std::nan(""), std::numeric_limits<double>::infinity(), -0.1}) {
    CHECK_THROWS_WITH(b.update_priorities({0, 1}, {3.0, bad}), Catch::Contains("abs_td[1]"));
    CHECK(per.total() == total);
    CHECK(per.leaf(0) == Approx(std::pow(0.5 + cfg.priority_eps, cfg.alpha)));
  }
  CHECK_THROWS_WITH(b.update_priorities({0, 9}, {1.0, 1.0}), Catch::Contains("indices[1]"));
  CHECK_THROWS_WITH(b.update_priorities({0}, {1.0, 1.0}), Catch::Contains("as long as indices"));
  b.add(0, 1.0, ob(9), true, false);
  CHECK_THROWS_WITH(b.add(0, 1.0, ob(10), false, false), Catch::Contains("episode ended"));
}

TEST_CASE("ReplayBuffer: a batch still held is never overwritten by the next sample", "[replay][buffer]") {
  ReplayConfig cfg;
  cfg.capacity = 40;
  ReplayBuffer b(cfg, {2}, 3, 0.9, 4);
  b.begin_episode(ob(0));
  for (int i = 1; i <= 40; ++i) b.add(i % 2, double(i), ob(float(i)), false, false);
  const Batch held = b.sample(16, 0.5);
  const torch::Tensor obs_copy = held.obs.clone(), w_copy = held.weights.clone(), a_copy = held.actions.clone();
  const void* held_ptr = held.obs.data_ptr();
  for (int k = 0; k < 5; ++k) {
    const Batch other = b.sample(16, 0.5);
    CHECK(other.obs.data_ptr() != held_ptr);
  }
  CHECK(torch::equal(held.obs, obs_copy));
  CHECK(torch::equal(held.weights, w_copy));
  CHECK(torch::equal(held.actions, a_copy));
}

TEST_CASE("ReplayBuffer: actions beyond one byte widen the action store without losing any", "[replay][buffer]") {
  ReplayBuffer b(uniform_cfg(8), {2}, 2, 0.9, 1);
  b.begin_episode(ob(0));
  const std::vector<int64_t> actions = {3, 255, 256, 7, 65535, 65536, INT32_MAX, 0, 12, 70000};
  for (size_t i = 0; i < actions.size(); ++i) b.add(actions[i], 0.0, ob(float(i + 1)), false, false);
  std::vector<int64_t> slots(8);
  for (int64_t s = 0; s < 8; ++s) slots[s] = s;
  const Batch batch = b.gather(slots);
  for (int64_t s = 0; s < 8; ++s) {
    // Slot s holds the newest transition g with g mod 8 == s (10 added: g = 8, 9 in slots 0, 1).
    const size_t g = s < 2 ? size_t(s + 8) : size_t(s);
    CHECK(batch.actions[s].item<int64_t>() == actions[g]);
  }
  const auto parts = b.resident_parts();
  size_t sum = 0;
  for (const auto& p : parts) sum += p.second;
  CHECK(sum == b.resident_bytes());
}

TEST_CASE("ReplayBuffer: per-transition metadata stays within a few bytes", "[replay][buffer][memory]") {
  // 25-dim float vectors, 30-step episodes: everything but the observations (o_0 of each episode
  // included) must stay near 10 bytes per transition, plus the 4-byte float32 priority leaves.
  ReplayConfig cfg;
  cfg.capacity = 20000;
  ReplayBuffer b(cfg, {25}, 8, 0.99, 1);
  const std::vector<float> o(25, 0.5f);
  for (int64_t i = 0; i < cfg.capacity + 500; ++i) {
    if (i % 30 == 0) b.begin_episode(o);
    b.add(i % 5, 0.1, o, false, i % 30 == 29);
  }
  (void)b.sample(64, 0.5);
  // Batch blocks and scratch are sized by the batch, not by N: left out of the per-transition figure.
  size_t extra = 0;
  for (const auto& p : b.resident_parts()) {
    INFO(p.first << ": " << double(p.second) / double(cfg.capacity) << " B per transition");
    if (p.first != "observation ring" && p.first.rfind("batch blocks", 0) != 0 && p.first.rfind("scratch", 0) != 0)
      extra += p.second;
    CHECK(p.second > 0);
  }
  CHECK(double(extra) / double(cfg.capacity) < 15.0);
}
