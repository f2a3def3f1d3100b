#include "replay/sampler.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "tests/support/catch_torch.h"

#include "replay/replay_buffer.h"

using namespace mdqn::replay;

namespace {

// Pearson chi-square of observed counts against expected probabilities.
double chi_square(const std::vector<int64_t>& counts, const std::vector<double>& probs, int64_t draws) {
  double chi = 0;
  for (size_t i = 0; i < counts.size(); ++i) {
    const double e = probs[i] * static_cast<double>(draws);
    chi += (static_cast<double>(counts[i]) - e) * (static_cast<double>(counts[i]) - e) / e;
  }
  return chi;
}

// 1e5 draws in batches of 64 from a prioritized sampler with the given |delta| per slot.
std::vector<int64_t> draw_counts(PrioritizedSampler& s, int64_t slots, uint64_t seed, int64_t* draws) {
  Rng rng(seed);
  std::vector<int64_t> counts(slots, 0), idx(64);
  std::vector<float> w(64);
  *draws = 0;
  while (*draws < 100000) {
    s.sample(64, 0.4, rng, idx.data(), w.data());
    for (int64_t i : idx) ++counts[i];
    *draws += 64;
  }
  return counts;
}

ReplayBuffer filled_buffer(const ReplayConfig& cfg, int64_t transitions) {
  ReplayBuffer b(cfg, {2}, 3, 0.9, 11);
  b.begin_episode({0.f, 0.f});
  for (int64_t i = 0; i < transitions; ++i) b.add(i % 3, 1.0, {float(i), 1.f}, false, false);
  return b;
}

}  // namespace

TEST_CASE("PrioritizedSampler: frequencies follow priority^alpha (chi-square, 1e5 draws)", "[replay][sampler]") {
  const int64_t n = 10;
  PrioritizedOptions o;
  o.alpha = 0.6;
  PrioritizedSampler s(n, o);
  std::vector<int64_t> slots;
  std::vector<double> td;
  for (int64_t i = 0; i < n; ++i) {
    s.set_ready(i);
    slots.push_back(i);
    td.push_back(0.1 * double(i + 1) * double(i + 1));  // spread over two orders of magnitude
  }
  s.update(slots, td);
  std::vector<double> p(n), wrong(n);
  double total = 0, total_wrong = 0;
  for (int64_t i = 0; i < n; ++i) {
    p[i] = std::pow(td[i] + o.eps, o.alpha);
    wrong[i] = td[i] + o.eps;  // alpha applied twice or not at all would look like this
    total += p[i];
    total_wrong += wrong[i];
  }
  for (int64_t i = 0; i < n; ++i) {
    p[i] /= total;
    wrong[i] /= total_wrong;
  }
  int64_t draws = 0;
  const auto counts = draw_counts(s, n, 2024, &draws);
  // Critical value of chi-square with 9 degrees of freedom at p = 0.001.
  CHECK(chi_square(counts, p, draws) < 27.877);
  // The same statistic against alpha = 1 rejects: the check has power.
  CHECK(chi_square(counts, wrong, draws) > 1000.0);
}

TEST_CASE("UniformSampler: frequencies are uniform over stored transitions (chi-square)", "[replay][sampler]") {
  ReplayConfig cfg;
  cfg.capacity = 12;
  cfg.sampler = "uniform";
  ReplayBuffer b = filled_buffer(cfg, 30);  // wrapped twice
  std::vector<int64_t> counts(12, 0);
  int64_t draws = 0;
  while (draws < 100000) {
    const Batch batch = b.sample(10, 0.5);
    for (int64_t i : batch.indices) ++counts[i];
    REQUIRE(batch.weights.eq(1.f).all().item<bool>());
    draws += 10;
  }
  // Critical value of chi-square with 11 degrees of freedom at p = 0.001.
  CHECK(chi_square(counts, std::vector<double>(12, 1.0 / 12), draws) < 31.264);
}

TEST_CASE("PrioritizedSampler: new transitions enter at the largest priority seen", "[replay][sampler]") {
  PrioritizedOptions o;
  o.alpha = 0.5;
  PrioritizedSampler s(4, o);
  s.set_ready(0);
  CHECK(s.leaf(0) == Approx(1.0));  // max_p starts at 1
  s.update({0}, {8.0});
  s.set_ready(1);
  CHECK(s.leaf(1) == Approx(std::sqrt(8.0 + o.eps)));  // raw max kept, alpha applied once
  s.update({0}, {0.0});
  s.set_ready(2);
  CHECK(s.leaf(2) == Approx(std::sqrt(8.0 + o.eps)));  // the maximum never decreases
  CHECK(s.size() == 3);
  s.clear(1);
  CHECK(s.size() == 2);
  CHECK_FALSE(s.is_ready(1));
}

TEST_CASE("PrioritizedSampler: clip_priority_td clips |delta| at 1", "[replay][sampler]") {
  PrioritizedOptions o;
  o.alpha = 1.0;
  o.clip_td = true;
  PrioritizedSampler s(2, o);
  s.set_ready(0);
  s.set_ready(1);
  s.update({0, 1}, {5.0, 0.25});
  CHECK(s.leaf(0) == Approx(1.0 + o.eps));
  CHECK(s.leaf(1) == Approx(0.25 + o.eps));
}

TEST_CASE("ReplayBuffer: IS weights match (N P(i))^-beta over the batch or global maximum", "[replay][sampler]") {
  for (const char* norm : {"batch_max", "global_max"}) {
    DYNAMIC_SECTION(norm) {
      ReplayConfig cfg;
      cfg.capacity = 20;
      cfg.alpha = 0.7;
      cfg.weight_norm = norm;
      ReplayBuffer b = filled_buffer(cfg, 20);
      std::vector<int64_t> all(20);
      std::vector<double> td(20);
      for (int64_t i = 0; i < 20; ++i) {
        all[i] = i;
        td[i] = 0.05 * double(i) * double(i % 7 + 1);
      }
      b.update_priorities(all, td);
      std::vector<double> p(20);
      double total = 0, min_p = 1e300;
      for (int64_t i = 0; i < 20; ++i) {
        p[i] = std::pow(td[i] + cfg.priority_eps, cfg.alpha);
        total += p[i];
        min_p = std::min(min_p, p[i]);
      }
      const double beta = 0.55;
      for (int rep = 0; rep < 5; ++rep) {
        const Batch batch = b.sample(16, beta);
        std::vector<double> w;
        double max_w = 0;
        for (int64_t i : batch.indices) {
          w.push_back(std::pow(20.0 * p[i] / total, -beta));
          max_w = std::max(max_w, w.back());
        }
        if (std::string(norm) == "global_max") max_w = std::pow(20.0 * min_p / total, -beta);
        for (size_t j = 0; j < w.size(); ++j)
          CHECK(batch.weights[j].item<float>() == Approx(w[j] / max_w).epsilon(1e-6));
      }
    }
  }
}

TEST_CASE("annealed_beta: linear from beta0 to 1, then held", "[replay][sampler]") {
  CHECK(annealed_beta(0.4, 0, 100) == Approx(0.4));
  CHECK(annealed_beta(0.4, 50, 100) == Approx(0.7));
  CHECK(annealed_beta(0.4, 100, 100) == Approx(1.0));
  CHECK(annealed_beta(0.4, 1000, 100) == Approx(1.0));
  CHECK(annealed_beta(0.4, -5, 100) == Approx(0.4));
}
