#pragma once
// Two-sample t-tests (Welch and Student, two-sided) and Cohen's d, as the paper's tables use them.
// Results are empty optionals with a reason when undefined (n < 2, zero variance), never NaN.
#include <optional>
#include <string>
#include <vector>

namespace mdqn::experiments::stats {

/// Which two-sample t-test: Welch (unequal variances, Welch-Satterthwaite df; scipy
/// ttest_ind(equal_var=False)) or Student (pooled variance, df = n1 + n2 - 2; scipy's default).
enum class TTestKind { kWelch, kStudent };

/// "welch" or "student".
std::string to_string(TTestKind kind);
/// Parses "welch" / "student"; throws std::invalid_argument naming the expected values otherwise.
TTestKind parse_t_test_kind(const std::string& text);

/// Summary statistics of one sample: size, mean and sample standard deviation (n-1).
struct SampleStats {
  double n = 0;
  double mean = 0;
  double std = 0;
};

/// Result of a two-sided test of sample 1 against sample 2 (t > 0 when mean1 > mean2).
struct TTestResult {
  TTestKind kind = TTestKind::kWelch;
  std::optional<double> t;
  std::optional<double> df;       ///< degrees of freedom (non-integer for Welch)
  std::optional<double> p_value;  ///< two-sided, 2 * P(T_df > |t|) from Boost.Math's students_t
  std::string undefined_reason;   ///< why t is empty ("fewer than 2 seeds in ..."); "" when defined
  bool defined() const { return t.has_value(); }
};

/// t-test from summary statistics (scipy.stats.ttest_ind_from_stats). Needs n >= 2 in both and a
/// non-zero standard error; otherwise the result is undefined with a reason.
TTestResult t_test_from_stats(const SampleStats& a, const SampleStats& b, TTestKind kind);

/// t-test of two score vectors (scipy.stats.ttest_ind(a, b, equal_var = kind == kStudent)).
TTestResult t_test(const std::vector<double>& a, const std::vector<double>& b, TTestKind kind);
TTestResult welch_t_test(const std::vector<double>& a, const std::vector<double>& b);
TTestResult student_t_test(const std::vector<double>& a, const std::vector<double>& b);

/// Two-sided p-value of a t statistic with `df` degrees of freedom (df > 0, may be non-integer).
double two_sided_p_value(double t, double df);

/// Cohen's d with the paper's pooled SD: (mean1 - mean2) / sqrt((s1^2 + s2^2) / 2) (equal-n form,
/// used by the paper's tables even when n differs). Empty when n < 2 in either or both SDs are 0.
std::optional<double> cohens_d(const SampleStats& a, const SampleStats& b);
std::optional<double> cohens_d(const std::vector<double>& a, const std::vector<double>& b);

/// Summary statistics of a score vector (std = 0 when n < 2, where callers must not use it).
SampleStats sample_stats(const std::vector<double>& scores);

}  // namespace mdqn::experiments::stats
