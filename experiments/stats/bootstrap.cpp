#include "experiments/stats/bootstrap.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "experiments/stats/descriptive.h"

namespace mdqn::experiments::stats {

namespace {

// std::uniform_int_distribution differs between standard libraries; this rejection sampler over
// the (standardised) mt19937_64 stream gives the same indices everywhere.
uint64_t uniform_index(std::mt19937_64& rng, uint64_t n) {
  const uint64_t max = std::numeric_limits<uint64_t>::max();
  const uint64_t limit = max - (max % n + 1) % n;  // largest multiple of n, minus 1
  uint64_t x = rng();
  while (x > limit) x = rng();
  return x % n;
}

void check_options(const BootstrapOptions& o) {
  if (o.replicates < 1) {
    throw std::invalid_argument("bootstrap replicates: expected >= 1, got " + std::to_string(o.replicates));
  }
  if (!(o.confidence > 0 && o.confidence < 1)) {
    throw std::invalid_argument("bootstrap confidence: expected a value in (0, 1), got " + std::to_string(o.confidence));
  }
}

}  // namespace

double percentile(std::vector<double> values, double q) {
  if (values.empty()) throw std::invalid_argument("percentile: expected at least 1 value, got 0");
  if (!(q >= 0 && q <= 100)) throw std::invalid_argument("percentile: expected q in [0, 100], got " + std::to_string(q));
  std::sort(values.begin(), values.end());
  const double pos = q / 100.0 * static_cast<double>(values.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, values.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return values[lo] + (values[hi] - values[lo]) * frac;
}

std::vector<double> stratified_bootstrap_replicates(const std::vector<std::vector<double>>& strata,
                                                    const StrataStatistic& statistic,
                                                    const BootstrapOptions& options) {
  check_options(options);
  if (strata.empty()) throw std::invalid_argument("stratified bootstrap: expected at least 1 stratum, got 0");
  for (std::size_t s = 0; s < strata.size(); ++s) {
    if (strata[s].empty()) {
      throw std::invalid_argument("stratified bootstrap: stratum " + std::to_string(s) + " is empty");
    }
  }
  std::mt19937_64 rng(options.seed);
  std::vector<std::vector<double>> resample(strata.size());
  for (std::size_t s = 0; s < strata.size(); ++s) resample[s].resize(strata[s].size());
  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(options.replicates));
  for (int64_t r = 0; r < options.replicates; ++r) {
    for (std::size_t s = 0; s < strata.size(); ++s) {
      const auto m = static_cast<uint64_t>(strata[s].size());
      for (auto& x : resample[s]) x = strata[s][uniform_index(rng, m)];
    }
    out.push_back(statistic(resample));
  }
  return out;
}

Interval stratified_bootstrap_ci(const std::vector<std::vector<double>>& strata, const StrataStatistic& statistic,
                                 const BootstrapOptions& options) {
  const std::vector<double> reps = stratified_bootstrap_replicates(strata, statistic, options);
  const double alpha = 1 - options.confidence;
  return {percentile(reps, 100 * alpha / 2), percentile(reps, 100 * (1 - alpha / 2))};
}

Interval iqm_bootstrap_ci(const std::vector<double>& scores, const BootstrapOptions& options) {
  return stratified_bootstrap_ci({scores}, iqm_of_strata, options);
}

}  // namespace mdqn::experiments::stats
