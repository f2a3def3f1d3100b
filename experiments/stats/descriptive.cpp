#include "experiments/stats/descriptive.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mdqn::experiments::stats {

namespace {

void require_finite(const std::vector<double>& scores, const char* what) {
  for (std::size_t i = 0; i < scores.size(); ++i) {
    if (!std::isfinite(scores[i])) {
      throw std::invalid_argument(std::string(what) + ": expected finite scores, got " + std::to_string(scores[i]) +
                                  " at index " + std::to_string(i));
    }
  }
}

}  // namespace

double mean(const std::vector<double>& scores) {
  if (scores.empty()) throw std::invalid_argument("mean: expected at least 1 score, got 0");
  double sum = 0;
  for (double x : scores) sum += x;
  return sum / static_cast<double>(scores.size());
}

double sample_variance(const std::vector<double>& scores) {
  if (scores.size() < 2) {
    throw std::invalid_argument("sample_variance: expected at least 2 scores (n-1 denominator), got " +
                                std::to_string(scores.size()));
  }
  // Two-pass: subtracting the mean first keeps precision when scores are large and close together.
  const double m = mean(scores);
  double ss = 0;
  for (double x : scores) ss += (x - m) * (x - m);
  return ss / static_cast<double>(scores.size() - 1);
}

double sample_std(const std::vector<double>& scores) { return std::sqrt(sample_variance(scores)); }

Describe describe(const std::vector<double>& scores) {
  require_finite(scores, "describe");
  Describe d;
  d.n = scores.size();
  if (scores.empty()) return d;
  d.max = *std::max_element(scores.begin(), scores.end());
  d.min = *std::min_element(scores.begin(), scores.end());
  d.mean = mean(scores);
  if (scores.size() >= 2) d.std = sample_std(scores);
  return d;
}

double iqm(std::vector<double> scores) {
  if (scores.empty()) throw std::invalid_argument("iqm: expected at least 1 score, got 0");
  std::sort(scores.begin(), scores.end());
  // scipy.stats.trim_mean: lowercut = int(proportiontocut * nobs), keep [lowercut, nobs - lowercut).
  const std::size_t cut = scores.size() / 4;
  double sum = 0;
  for (std::size_t i = cut; i < scores.size() - cut; ++i) sum += scores[i];
  return sum / static_cast<double>(scores.size() - 2 * cut);
}

double iqm_of_strata(const std::vector<std::vector<double>>& strata) {
  std::vector<double> pooled;
  for (const auto& s : strata) pooled.insert(pooled.end(), s.begin(), s.end());
  return iqm(std::move(pooled));
}

}  // namespace mdqn::experiments::stats
