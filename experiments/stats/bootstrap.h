#pragma once
// Stratified bootstrap confidence intervals (rliable's percentile method): resample runs with
// replacement independently inside each stratum (task / env), recompute the aggregate, take
// percentiles. A seeded, platform-independent RNG makes every interval reproducible.
#include <cstdint>
#include <functional>
#include <vector>

namespace mdqn::experiments::stats {

/// Settings of a bootstrap interval; defaults are rliable's (50 000 replicates, 95 %).
struct BootstrapOptions {
  int64_t replicates = 50000;  ///< number of bootstrap resamples, >= 1
  double confidence = 0.95;    ///< coverage of the two-sided percentile interval, in (0, 1)
  uint64_t seed = 0;           ///< seed of the mt19937_64 that draws the resample indices
};

/// A closed interval [low, high].
struct Interval {
  double low = 0;
  double high = 0;
};

/// Aggregate of stratified scores, e.g. iqm_of_strata.
using StrataStatistic = std::function<double(const std::vector<std::vector<double>>&)>;

/// The q-th percentile (q in [0, 100]) with linear interpolation between order statistics
/// (numpy.percentile's default). Throws std::invalid_argument on an empty input or q out of range.
double percentile(std::vector<double> values, double q);

/// `options.replicates` values of `statistic` over stratified resamples of `strata`: each resample
/// draws, for every stratum of size m, m indices uniformly with replacement from that stratum.
/// Throws std::invalid_argument if a stratum is empty or the options are out of range.
std::vector<double> stratified_bootstrap_replicates(const std::vector<std::vector<double>>& strata,
                                                    const StrataStatistic& statistic,
                                                    const BootstrapOptions& options);

/// Percentile interval of the replicates: [P(alpha/2), P(1 - alpha/2)] with alpha = 1 - confidence.
Interval stratified_bootstrap_ci(const std::vector<std::vector<double>>& strata, const StrataStatistic& statistic,
                                 const BootstrapOptions& options = {});

/// IQM with its stratified-bootstrap interval over a single stratum (one table row).
Interval iqm_bootstrap_ci(const std::vector<double>& scores, const BootstrapOptions& options = {});

}  // namespace mdqn::experiments::stats
