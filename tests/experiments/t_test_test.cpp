#include "experiments/stats/t_test.h"

#include <catch2/catch.hpp>
#include <cmath>

#include "experiments/stats/descriptive.h"

// Reference values computed once with SciPy 1.17.1 / NumPy (run: .venv/bin/python <script below>):
//   from scipy import stats; import numpy as np
//   A=[20.1,19.5,20.8,18.9,20.3]; B=[17.2,18.0,16.5,18.4,17.1]
//   C=[1.2,3.4,2.2,5.1,0.7,2.9,4.4]; D=[10.5,7.2,12.9]
//   stats.ttest_ind(a, b, equal_var=False)   # Welch;   equal_var=True: Student
//   d = (mean(a)-mean(b)) / sqrt((var(a,ddof=1)+var(b,ddof=1))/2)
//   stats.ttest_ind_from_stats(17.52,1.45,5, 20.99,2.34,5, equal_var=False)   # paper Table 2
//   2*stats.t.sf(12, 3.7); 2*stats.t.sf(0.3, 1.2)
// The script is kept in full in docs/statistics.md.

using namespace mdqn::experiments::stats;
using Catch::Matchers::WithinRel;

namespace {
const std::vector<double> kA = {20.1, 19.5, 20.8, 18.9, 20.3};
const std::vector<double> kB = {17.2, 18.0, 16.5, 18.4, 17.1};
const std::vector<double> kC = {1.2, 3.4, 2.2, 5.1, 0.7, 2.9, 4.4};
const std::vector<double> kD = {10.5, 7.2, 12.9};
}  // namespace

TEST_CASE("Welch t-test: equal sizes match scipy ttest_ind(equal_var=False)", "[experiments][stats][t_test]") {
  const TTestResult r = welch_t_test(kA, kB);
  REQUIRE(r.defined());
  CHECK_THAT(*r.t, WithinRel(5.2516920186065787, 1e-12));
  CHECK_THAT(*r.df, WithinRel(7.9938208595820885, 1e-12));
  CHECK_THAT(*r.p_value, WithinRel(0.00077417685979059799, 1e-9));
  CHECK(r.undefined_reason.empty());
}

TEST_CASE("Welch t-test: unequal sizes and variances match scipy", "[experiments][stats][t_test]") {
  const TTestResult r = welch_t_test(kC, kD);
  REQUIRE(r.defined());
  CHECK_THAT(*r.t, WithinRel(-4.1786222006013771, 1e-12));
  CHECK_THAT(*r.df, WithinRel(2.5630611510031867, 1e-12));
  CHECK_THAT(*r.p_value, WithinRel(0.033761858730688377, 1e-9));
}

TEST_CASE("Student t-test: pooled variance matches scipy ttest_ind(equal_var=True)", "[experiments][stats][t_test]") {
  const TTestResult ab = student_t_test(kA, kB);
  CHECK_THAT(*ab.t, WithinRel(5.2516920186065787, 1e-12));
  CHECK(*ab.df == 8.0);
  CHECK_THAT(*ab.p_value, WithinRel(0.000772246981589186, 1e-9));
  const TTestResult cd = student_t_test(kC, kD);
  CHECK_THAT(*cd.t, WithinRel(-5.3376713029822769, 1e-12));
  CHECK(*cd.df == 8.0);
  CHECK_THAT(*cd.p_value, WithinRel(0.00069607995972525278, 1e-9));
}

TEST_CASE("Cohen's d: pooled SD sqrt((s1^2 + s2^2) / 2) matches the hand formula", "[experiments][stats][t_test]") {
  CHECK_THAT(*cohens_d(kA, kB), WithinRel(3.3214616697048331, 1e-12));
  CHECK_THAT(*cohens_d(kC, kD), WithinRel(-3.1690157584930323, 1e-12));
  CHECK_THAT(*cohens_d(kB, kA), WithinRel(-3.3214616697048331, 1e-12));
}

TEST_CASE("t-test from stats: reproduces the paper's Table 2 row (Mamba clip 1.0 vs 0.5) with Welch",
          "[experiments][stats][t_test]") {
  const SampleStats clip10{5, 17.52, 1.45};
  const SampleStats clip05{5, 20.99, 2.34};
  const TTestResult welch = t_test_from_stats(clip10, clip05, TTestKind::kWelch);
  CHECK_THAT(*welch.t, WithinRel(-2.8186056036611169, 1e-12));
  CHECK_THAT(*welch.p_value, WithinRel(0.027132006848213173, 1e-9));
  // The paper prints t = -2.808, p = 0.0275, d = -1.776 (from unrounded scores); Student would give p = 0.0225.
  CHECK(std::fabs(*welch.p_value - 0.0275) < 0.001);
  const TTestResult student = t_test_from_stats(clip10, clip05, TTestKind::kStudent);
  CHECK_THAT(*student.p_value, WithinRel(0.022542237161561032, 1e-9));
  CHECK(std::fabs(*cohens_d(clip10, clip05) - (-1.776)) < 0.01);
}

TEST_CASE("two-sided p-value: non-integer df and extreme t match scipy t.sf", "[experiments][stats][t_test]") {
  CHECK_THAT(two_sided_p_value(-12.0, 3.7), WithinRel(0.00042678739938124501, 1e-9));
  CHECK_THAT(two_sided_p_value(0.3, 1.2), WithinRel(0.80777281131704648, 1e-9));
  CHECK(two_sided_p_value(0.0, 4.0) == Approx(1.0));
  CHECK(two_sided_p_value(1e6, 8.0) > 0.0);  // complement keeps a tiny positive p instead of 0 - 0
  CHECK_THROWS_WITH(two_sided_p_value(1.0, 0.0), Catch::Contains("expected df > 0, got 0"));
}

TEST_CASE("t-test: fewer than 2 seeds gives an undefined result with a reason, never NaN",
          "[experiments][stats][t_test]") {
  const TTestResult r = welch_t_test({1.0}, kA);
  CHECK_FALSE(r.defined());
  CHECK_FALSE(r.p_value.has_value());
  CHECK_FALSE(r.df.has_value());
  CHECK(r.undefined_reason == "fewer than 2 seeds (n = 1 vs 5)");
  CHECK_FALSE(cohens_d({1.0}, kA).has_value());
  CHECK_FALSE(student_t_test(kA, {}).defined());
}

TEST_CASE("t-test: two constant rows have no test and no effect size", "[experiments][stats][t_test]") {
  const TTestResult r = welch_t_test({-21, -21, -21}, {-21, -21, -21});
  CHECK_FALSE(r.defined());
  CHECK(r.undefined_reason == "zero variance in both rows");
  CHECK_FALSE(cohens_d(std::vector<double>{-21, -21, -21}, std::vector<double>{-20, -20, -20}).has_value());
  // One constant row against a varying one is still a valid Welch test.
  CHECK(welch_t_test({-21, -21, -21}, kA).defined());
}

TEST_CASE("t-test: bad summary statistics and kind names are rejected with the values", "[experiments][stats][t_test]") {
  CHECK_THROWS_WITH(t_test_from_stats({5, 1.0, -1.0}, {5, 1.0, 1.0}, TTestKind::kWelch),
                    Catch::Contains("sample a") && Catch::Contains("std = -1"));
  CHECK_THROWS_WITH(welch_t_test({1.0, NAN}, kA), Catch::Contains("expected finite scores"));
  CHECK(parse_t_test_kind("student") == TTestKind::kStudent);
  CHECK_THROWS_WITH(parse_t_test_kind("Welch"), Catch::Contains("expected 'welch' or 'student', got 'Welch'"));
}
