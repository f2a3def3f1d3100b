#include "experiments/stats/t_test.h"

#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <stdexcept>

#include "experiments/stats/descriptive.h"

namespace mdqn::experiments::stats {

std::string to_string(TTestKind kind) { return kind == TTestKind::kWelch ? "welch" : "student"; }

TTestKind parse_t_test_kind(const std::string& text) {
  if (text == "welch") return TTestKind::kWelch;
  if (text == "student") return TTestKind::kStudent;
  throw std::invalid_argument("t-test kind: expected 'welch' or 'student', got '" + text + "'");
}

SampleStats sample_stats(const std::vector<double>& scores) {
  const Describe d = describe(scores);
  return {static_cast<double>(d.n), d.mean.value_or(0.0), d.std.value_or(0.0)};
}

double two_sided_p_value(double t, double df) {
  if (!(df > 0) || !std::isfinite(df)) {
    throw std::invalid_argument("two_sided_p_value: expected df > 0, got " + std::to_string(df));
  }
  if (std::isnan(t)) throw std::invalid_argument("two_sided_p_value: t is NaN");
  const boost::math::students_t dist(df);
  // The complement keeps precision for large |t| where 1 - cdf would round to 0.
  return 2.0 * boost::math::cdf(boost::math::complement(dist, std::fabs(t)));
}

namespace {

void require_valid(const SampleStats& s, const char* which) {
  if (!(s.n >= 0) || !std::isfinite(s.mean) || !(s.std >= 0) || !std::isfinite(s.std)) {
    throw std::invalid_argument(std::string("t-test sample ") + which + ": expected n >= 0, finite mean and std >= 0, got n = " +
                                std::to_string(s.n) + ", mean = " + std::to_string(s.mean) + ", std = " + std::to_string(s.std));
  }
}

}  // namespace

TTestResult t_test_from_stats(const SampleStats& a, const SampleStats& b, TTestKind kind) {
  require_valid(a, "a");
  require_valid(b, "b");
  TTestResult r;
  r.kind = kind;
  if (a.n < 2 || b.n < 2) {
    r.undefined_reason = "fewer than 2 seeds (n = " + std::to_string(static_cast<long>(a.n)) + " vs " +
                         std::to_string(static_cast<long>(b.n)) + ")";
    return r;
  }
  const double va = a.std * a.std;
  const double vb = b.std * b.std;
  double se = 0;
  double df = 0;
  if (kind == TTestKind::kWelch) {
    const double qa = va / a.n;
    const double qb = vb / b.n;
    se = std::sqrt(qa + qb);
    const double denom = qa * qa / (a.n - 1) + qb * qb / (b.n - 1);
    df = denom > 0 ? (qa + qb) * (qa + qb) / denom : 0;
  } else {
    df = a.n + b.n - 2;
    const double pooled = ((a.n - 1) * va + (b.n - 1) * vb) / df;
    se = std::sqrt(pooled * (1 / a.n + 1 / b.n));
  }
  if (!(se > 0) || !(df > 0)) {
    // The paper shows a dash here: identical constant scores give no test at all.
    r.undefined_reason = "zero variance in both rows";
    return r;
  }
  r.t = (a.mean - b.mean) / se;
  r.df = df;
  r.p_value = two_sided_p_value(*r.t, df);
  return r;
}

TTestResult t_test(const std::vector<double>& a, const std::vector<double>& b, TTestKind kind) {
  return t_test_from_stats(sample_stats(a), sample_stats(b), kind);
}

TTestResult welch_t_test(const std::vector<double>& a, const std::vector<double>& b) {
  return t_test(a, b, TTestKind::kWelch);
}

TTestResult student_t_test(const std::vector<double>& a, const std::vector<double>& b) {
  return t_test(a, b, TTestKind::kStudent);
}

std::optional<double> cohens_d(const SampleStats& a, const SampleStats& b) {
  if (a.n < 2 || b.n < 2) return std::nullopt;
  const double pooled = std::sqrt((a.std * a.std + b.std * b.std) / 2);
  if (!(pooled > 0)) return std::nullopt;
  return (a.mean - b.mean) / pooled;
}

std::optional<double> cohens_d(const std::vector<double>& a, const std::vector<double>& b) {
  return cohens_d(sample_stats(a), sample_stats(b));
}

}  // namespace mdqn::experiments::stats
