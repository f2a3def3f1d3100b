// LunarLander-v3 against upstream Gymnasium 1.4.0 (pybox2d 2.3.10 physics): episode outcomes of
// the heuristic, random and no-op policies over seeds 0..999, recorded by
// scripts/parity/lunar_upstream.py into tests/envs/data/lunar_upstream_*.csv, and the reset
// observations. Box2D 2.4.1 cannot replay 2.3 trajectories, so the episode checks are statistical
// (docs/envs.md); figures measured on this same engine (Box2D 2.4.1) are checked too.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "tests/envs/lunar_test_util.h"

using namespace mdqn::envs;
using namespace mdqn::testing;

namespace {

struct Row {
  uint64_t seed = 0;
  double ret = 0.0;
  int64_t length = 0;
  std::string outcome;
};

std::vector<std::vector<std::string>> read_csv(const std::string& name) {
  // scripts/parity/lunar_parity.py points this at freshly recorded live-upstream data.
  const char* live = std::getenv("MDQN_LUNAR_UPSTREAM_DIR");
  const std::string dir = live && *live ? std::string(live) : std::string(MDQN_SOURCE_DIR) + "/tests/envs/data";
  const std::string path = dir + "/" + name;
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path + " (regenerate with scripts/parity/lunar_upstream.py)");
  std::vector<std::vector<std::string>> rows;
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    rows.push_back(cells);
  }
  return rows;
}

std::vector<Row> upstream(const std::string& policy) {
  std::vector<Row> rows;
  for (const auto& c : read_csv("lunar_upstream_" + policy + ".csv"))
    rows.push_back({std::stoull(c.at(0)), std::stod(c.at(1)), std::stoll(c.at(2)), c.at(3)});
  return rows;
}

std::string outcome(const LunarEpisode& e) {
  if (e.terminated && e.last_reward == 100.0) return "landed";
  if (e.terminated) return std::abs(e.last_obs[0]) >= 1.0f ? "out" : "crash";
  return "truncated";
}

/// Our episodes over the same seeds; the random policy's action stream is default_rng(first seed).
std::vector<Row> ours(const std::vector<Row>& ref, LunarPolicy policy) {
  LunarLander env;
  NumpyRng actions(ref.front().seed);
  std::vector<Row> rows;
  for (const Row& r : ref) {
    const LunarEpisode e = lunar_episode(env, r.seed, policy, &actions);
    rows.push_back({r.seed, e.ret, e.length, outcome(e)});
  }
  return rows;
}

struct Summary {
  double mean = 0, std = 0, median = 0, mean_length = 0;
  double at_least_200 = 0;  ///< fraction of returns >= 200 (upstream's "solved")
  int64_t min_length = 0, max_length = 0;
  std::map<std::string, double> fraction;
};

Summary summarize(const std::vector<Row>& rows) {
  Summary s;
  std::vector<double> r;
  for (const Row& x : rows) {
    r.push_back(x.ret);
    s.mean += x.ret;
    s.mean_length += static_cast<double>(x.length);
    s.fraction[x.outcome] += 1.0 / static_cast<double>(rows.size());
    if (x.ret >= 200) s.at_least_200 += 1.0 / static_cast<double>(rows.size());
  }
  const auto [lo, hi] = std::minmax_element(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    return a.length < b.length;
  });
  s.min_length = lo->length;
  s.max_length = hi->length;
  const double n = static_cast<double>(rows.size());
  s.mean /= n;
  s.mean_length /= n;
  for (double v : r) s.std += (v - s.mean) * (v - s.mean) / (n - 1);
  s.std = std::sqrt(s.std);
  std::sort(r.begin(), r.end());
  s.median = r[r.size() / 2];
  return s;
}

/// Fraction of episodes with this outcome (0 when none).
double share(const Summary& s, const std::string& outcome) {
  const auto it = s.fraction.find(outcome);
  return it == s.fraction.end() ? 0.0 : it->second;
}

/// Two-sample Kolmogorov-Smirnov statistic of the returns.
double ks_statistic(const std::vector<Row>& a, const std::vector<Row>& b) {
  std::vector<double> x, y;
  for (const Row& r : a) x.push_back(r.ret);
  for (const Row& r : b) y.push_back(r.ret);
  std::sort(x.begin(), x.end());
  std::sort(y.begin(), y.end());
  size_t i = 0, j = 0;
  double d = 0;
  while (i < x.size() && j < y.size()) {
    const double v = std::min(x[i], y[j]);
    while (i < x.size() && x[i] <= v) ++i;
    while (j < y.size() && y[j] <= v) ++j;
    d = std::max(d, std::abs(static_cast<double>(i) / x.size() - static_cast<double>(j) / y.size()));
  }
  return d;
}

/// KS critical value at significance alpha = 0.01 for samples of sizes n and m.
double ks_critical_001(size_t n, size_t m) {
  return 1.628 * std::sqrt(static_cast<double>(n + m) / (static_cast<double>(n) * static_cast<double>(m)));
}

/// Three standard errors of the difference of two medians (normal approximation,
/// SE(median) = 1.2533 * sd / sqrt(n)).
double median_tolerance(const Summary& a, size_t n, const Summary& b, size_t m) {
  return 3 * 1.2533 * std::sqrt(a.std * a.std / static_cast<double>(n) + b.std * b.std / static_cast<double>(m));
}

/// Three standard errors of the difference of two means.
double mean_tolerance(const Summary& a, size_t n, const Summary& b, size_t m) {
  return 3 * std::sqrt(a.std * a.std / static_cast<double>(n) + b.std * b.std / static_cast<double>(m));
}

/// Three standard errors of the difference of two outcome shares, at least 0.01.
double share_tolerance(double p, size_t n, double q, size_t m) {
  return std::max(0.01, 3 * std::sqrt(p * (1 - p) / static_cast<double>(n) + q * (1 - q) / static_cast<double>(m)));
}

struct Comparison {
  Summary up, cpp;
  double ks = 0, ks_crit = 0;
  size_t n = 0, m = 0;
  double median_tol() const { return median_tolerance(up, n, cpp, m); }
  double mean_tol() const { return mean_tolerance(up, n, cpp, m); }
  bool share_close(const std::string& outcome) const {
    const double p = share(up, outcome), q = share(cpp, outcome);
    return std::abs(p - q) < share_tolerance(p, n, q, m);
  }
};

Comparison compare(const std::string& policy, LunarPolicy p) {
  const auto ref = upstream(policy);
  REQUIRE(ref.size() >= 100);
  const auto mine = ours(ref, p);
  Comparison c{summarize(ref), summarize(mine), ks_statistic(ref, mine), ks_critical_001(ref.size(), mine.size()),
               ref.size(), mine.size()};
  INFO(policy << ": upstream mean " << c.up.mean << " std " << c.up.std << " median " << c.up.median << " length "
              << c.up.mean_length << " | ours mean " << c.cpp.mean << " std " << c.cpp.std << " median "
              << c.cpp.median << " length " << c.cpp.mean_length << " | KS " << c.ks << " (crit " << c.ks_crit << ")");
  WARN("parity " << policy << ": upstream " << c.up.mean << " +- " << c.up.std << ", ours " << c.cpp.mean << " +- "
                 << c.cpp.std << ", KS D = " << c.ks << " (alpha 0.01 critical " << c.ks_crit << ")");
  return c;
}

}  // namespace

TEST_CASE("LunarLander parity: seed 0..9 reset observations match upstream to 1e-3", "[envs][lunar][parity]") {
  LunarLander env;
  for (const auto& c : read_csv("lunar_upstream_reset.csv")) {
    const auto obs = env.reset(std::stoull(c.at(0)));
    for (int i = 0; i < 8; ++i) {
      CAPTURE(c.at(0), i);
      CHECK(obs[i] == Approx(std::stod(c.at(i + 1))).margin(1e-3));
    }
  }
}

TEST_CASE("LunarLander parity: with wind, reset observations and the generator stream match upstream", "[envs][lunar][parity]") {
  LunarLanderOptions o;
  o.enable_wind = true;
  LunarLander env(o);
  for (const auto& c : read_csv("lunar_upstream_reset_wind.csv")) {
    const auto obs = env.reset(std::stoull(c.at(0)));
    for (int i = 0; i < 8; ++i) {
      CAPTURE(c.at(0), i);
      CHECK(obs[i] == Approx(std::stod(c.at(i + 1))).margin(1e-3));
    }
    CHECK(env.rng().random() == std::stod(c.at(9)));
  }
}

// Tolerances: the two-sample KS test at alpha = 0.01 on the whole return distribution; medians
// and outcome shares within three standard errors of their difference. Means are compared with
// upstream only for the heuristic; for the poor policies they are held to the same-engine windows
// measured on Box2D 2.4.1, since that engine has a known heavier negative tail (docs/envs.md).
TEST_CASE("LunarLander parity: heuristic returns are distributed as upstream's", "[envs][lunar][parity]") {
  const Comparison c = compare("heuristic", LunarPolicy::kHeuristic);
  CHECK(c.ks < c.ks_crit);
  CHECK(std::abs(c.cpp.mean - c.up.mean) < c.mean_tol());
  CHECK(std::abs(c.cpp.median - c.up.median) < c.median_tol());
  CHECK(c.share_close("landed"));
  CHECK(c.share_close("crash"));
  CHECK(c.share_close("out"));
  // The heuristic's level on this engine.
  CHECK(c.cpp.mean >= 225.0);
  CHECK(c.cpp.mean <= 255.0);
  CHECK(c.cpp.at_least_200 >= 0.85);
  CHECK(share(c.cpp, "landed") >= 0.88);
}

TEST_CASE("LunarLander parity: random-policy returns are distributed as upstream's", "[envs][lunar][parity]") {
  const Comparison c = compare("random", LunarPolicy::kRandom);
  CHECK(c.ks < c.ks_crit);
  CHECK(std::abs(c.cpp.median - c.up.median) < c.median_tol());
  CHECK(c.share_close("out"));
  CHECK(c.share_close("crash"));
  CHECK(std::abs(c.cpp.mean_length - c.up.mean_length) < 0.1 * c.up.mean_length);
  // The random policy's level on this engine.
  CHECK(c.cpp.mean >= -230.0);
  CHECK(c.cpp.mean <= -160.0);
  CHECK(c.cpp.mean_length >= 85.0);
  CHECK(c.cpp.mean_length <= 100.0);
  CHECK(share(c.cpp, "out") == Approx(0.08).margin(0.03));
}

TEST_CASE("LunarLander parity: no-op returns are distributed as upstream's", "[envs][lunar][parity]") {
  const Comparison c = compare("noop", LunarPolicy::kNoop);
  CHECK(c.ks < c.ks_crit);
  CHECK(std::abs(c.cpp.median - c.up.median) < c.median_tol());
  CHECK(std::abs(c.cpp.mean_length - c.up.mean_length) < 0.1 * c.up.mean_length);
  // No-op on this engine: (almost) always a crash, after 48-234 steps.
  CHECK(share(c.cpp, "crash") >= 0.999);
  CHECK(c.cpp.min_length >= 48);
  CHECK(c.cpp.max_length <= 234);
  CHECK(c.cpp.mean >= -160.0);
  CHECK(c.cpp.mean <= -120.0);
}
