#pragma once
// Descriptive statistics over the per-run scores of one table row (one score per seed): Max, Min,
// Mean, sample Std (n-1) and the interquartile mean. Undefined values are empty optionals, never NaN.
#include <cstddef>
#include <optional>
#include <vector>

namespace mdqn::experiments::stats {

/// Max / Min / Mean / Std of n scores. `std` uses the n-1 denominator (numpy's ddof=1, scipy's
/// default for t-tests) and is empty for n < 2; the others are empty only for n = 0.
struct Describe {
  std::size_t n = 0;
  std::optional<double> max;
  std::optional<double> min;
  std::optional<double> mean;
  std::optional<double> std;  ///< sample standard deviation, sqrt(sum (x - mean)^2 / (n - 1))
};

/// Describes `scores`; throws std::invalid_argument if any score is NaN or infinite.
Describe describe(const std::vector<double>& scores);

/// Arithmetic mean; throws std::invalid_argument on an empty input.
double mean(const std::vector<double>& scores);

/// Sample variance with the n-1 denominator; throws std::invalid_argument for n < 2.
double sample_variance(const std::vector<double>& scores);

/// Sample standard deviation (n-1); throws std::invalid_argument for n < 2.
double sample_std(const std::vector<double>& scores);

/// Interquartile mean: the 25 % trimmed mean of rliable / scipy.stats.trim_mean(x, 0.25):
/// sort, drop floor(0.25 n) scores from each end, average the rest (n = 5 keeps the middle 3,
/// n <= 3 keeps all). Throws std::invalid_argument on an empty input.
double iqm(std::vector<double> scores);

/// The IQM of several strata (e.g. tasks) pooled together, as rliable aggregates runs x tasks.
double iqm_of_strata(const std::vector<std::vector<double>>& strata);

}  // namespace mdqn::experiments::stats
