#include "experiments/stats/bootstrap.h"

#include <catch2/catch.hpp>
#include <map>

#include "experiments/stats/descriptive.h"

using namespace mdqn::experiments::stats;

TEST_CASE("percentile: linear interpolation as numpy.percentile", "[experiments][stats][bootstrap]") {
  // np.percentile([1,2,3,4,10], [2.5, 97.5, 50]) = [1.1, 9.4, 3.0]
  CHECK(percentile({10, 1, 3, 2, 4}, 2.5) == Approx(1.1));
  CHECK(percentile({10, 1, 3, 2, 4}, 97.5) == Approx(9.4));
  CHECK(percentile({10, 1, 3, 2, 4}, 50) == 3.0);
  CHECK(percentile({10, 1, 3, 2, 4}, 0) == 1.0);
  CHECK(percentile({10, 1, 3, 2, 4}, 100) == 10.0);
  CHECK_THROWS_WITH(percentile({1.0}, 101), Catch::Contains("expected q in [0, 100], got 101"));
}

TEST_CASE("bootstrap: a single seed gives a zero-width interval at its score", "[experiments][stats][bootstrap]") {
  const Interval ci = iqm_bootstrap_ci({4.25}, {1000, 0.95, 7});
  CHECK(ci.low == 4.25);
  CHECK(ci.high == 4.25);
}

TEST_CASE("bootstrap: resampling {0, 1} gives means 0, 0.5, 1 with probabilities 1/4, 1/2, 1/4",
          "[experiments][stats][bootstrap]") {
  // With n = 2 the IQM keeps both draws, so each replicate is the mean of two fair coin picks.
  const auto reps = stratified_bootstrap_replicates({{0.0, 1.0}}, iqm_of_strata, {40000, 0.95, 3});
  std::map<double, int> counts;
  for (double r : reps) ++counts[r];
  REQUIRE(counts.size() == 3);
  CHECK(counts[0.0] / 40000.0 == Approx(0.25).margin(0.01));
  CHECK(counts[0.5] / 40000.0 == Approx(0.50).margin(0.01));
  CHECK(counts[1.0] / 40000.0 == Approx(0.25).margin(0.01));
  const Interval ci = stratified_bootstrap_ci({{0.0, 1.0}}, iqm_of_strata, {40000, 0.95, 3});
  CHECK(ci.low == 0.0);
  CHECK(ci.high == 1.0);
}

TEST_CASE("bootstrap: strata are resampled separately (pooled IQM of {0,0,0} and {10,10,10} stays 5)",
          "[experiments][stats][bootstrap]") {
  // A pooled (unstratified) bootstrap would draw e.g. six 10s; within-stratum resampling cannot.
  const Interval ci = stratified_bootstrap_ci({{0, 0, 0}, {10, 10, 10}}, iqm_of_strata, {2000, 0.95, 1});
  CHECK(ci.low == 5.0);
  CHECK(ci.high == 5.0);
}

TEST_CASE("bootstrap: same seed gives the same interval, another seed another one", "[experiments][stats][bootstrap]") {
  const std::vector<double> scores = {20.1, 19.5, 20.8, 18.9, 20.3, 17.0, 22.4};
  const Interval a = iqm_bootstrap_ci(scores, {5000, 0.95, 11});
  const Interval b = iqm_bootstrap_ci(scores, {5000, 0.95, 11});
  const Interval c = iqm_bootstrap_ci(scores, {5000, 0.90, 11});
  CHECK(a.low == b.low);
  CHECK(a.high == b.high);
  // A narrower coverage from the same draws gives a nested interval around the IQM.
  CHECK(c.low >= a.low);
  CHECK(c.high <= a.high);
  CHECK(a.low < iqm(scores));
  CHECK(a.high > iqm(scores));
  const auto r1 = stratified_bootstrap_replicates({scores}, iqm_of_strata, {50, 0.95, 11});
  const auto r2 = stratified_bootstrap_replicates({scores}, iqm_of_strata, {50, 0.95, 12});
  CHECK(r1 != r2);
}

TEST_CASE("bootstrap: bad options and empty strata are rejected with the values", "[experiments][stats][bootstrap]") {
  CHECK_THROWS_WITH(iqm_bootstrap_ci({1, 2}, {0, 0.95, 0}), Catch::Contains("replicates: expected >= 1, got 0"));
  CHECK_THROWS_WITH(iqm_bootstrap_ci({1, 2}, {10, 1.0, 0}), Catch::Contains("confidence: expected a value in (0, 1)"));
  CHECK_THROWS_WITH(stratified_bootstrap_ci({{1.0}, {}}, iqm_of_strata, {}), Catch::Contains("stratum 1 is empty"));
}
