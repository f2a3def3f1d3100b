#include "experiments/stats/descriptive.h"

#include <catch2/catch.hpp>
#include <cmath>

using namespace mdqn::experiments::stats;
using Catch::Matchers::WithinRel;

TEST_CASE("describe: Max, Min, Mean and the n-1 sample std", "[experiments][stats][descriptive]") {
  // numpy: np.std(A, ddof=1) = 0.73620649277223926 (np.std(A) with ddof=0 would be 0.6585).
  const Describe d = describe({20.1, 19.5, 20.8, 18.9, 20.3});
  CHECK(d.n == 5);
  CHECK(*d.max == 20.8);
  CHECK(*d.min == 18.9);
  CHECK_THAT(*d.mean, WithinRel(19.92, 1e-12));
  CHECK_THAT(*d.std, WithinRel(0.73620649277223926, 1e-12));
}

TEST_CASE("describe: one seed has no std, zero seeds have nothing", "[experiments][stats][descriptive]") {
  const Describe one = describe({3.5});
  CHECK(*one.mean == 3.5);
  CHECK(*one.max == 3.5);
  CHECK_FALSE(one.std.has_value());
  const Describe none = describe({});
  CHECK(none.n == 0);
  CHECK_FALSE(none.mean.has_value());
  CHECK_THROWS_WITH(sample_std({1.0}), Catch::Contains("expected at least 2 scores") && Catch::Contains("got 1"));
  CHECK_THROWS_WITH(describe({1.0, INFINITY}), Catch::Contains("expected finite scores") && Catch::Contains("index 1"));
}

TEST_CASE("IQM: the 25% trimmed mean of scipy.stats.trim_mean", "[experiments][stats][descriptive]") {
  // Hand-computed: n = 5 drops one score at each end -> mean(19.5, 20.1, 20.3) = 19.9667.
  CHECK_THAT(iqm({20.1, 19.5, 20.8, 18.9, 20.3}), WithinRel(59.9 / 3, 1e-12));
  // n = 4 drops one at each end; n = 8 drops two; n <= 3 keeps everything.
  CHECK(iqm({1, 2, 3, 100}) == 2.5);
  CHECK(iqm({100, 1, 2, 3, 4, 5, 6, 7}) == 4.5);
  CHECK(iqm({1, 2, 30}) == 11.0);
  CHECK(iqm({7}) == 7.0);
  CHECK_THROWS_WITH(iqm({}), Catch::Contains("expected at least 1 score, got 0"));
}

TEST_CASE("IQM of strata: pools runs of every stratum before trimming", "[experiments][stats][descriptive]") {
  // Pooled {0,0,0,10,10,10}: drop one at each end -> mean(0,0,10,10) = 5.
  CHECK(iqm_of_strata({{0, 0, 0}, {10, 10, 10}}) == 5.0);
}
