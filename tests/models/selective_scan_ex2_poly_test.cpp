// The polynomial exp2 of the CUDA backward's decays, built for the host: CI has no GPU, and the
// function is the same source on both (its SASS instances are not changed by being host-callable).
// Its accuracy must stay at ex2.approx's level, powers of two must be exact, and inputs outside the
// exponent range must clamp, not wrap.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>

#include "models/ops/selective_scan/selective_scan_ex2_poly.h"

using mdqn::ops::detail::ex2_poly;

namespace {
double rel_error(float x) { return std::fabs(double(ex2_poly(x)) / std::exp2(double(x)) - 1.0); }
}  // namespace

TEST_CASE("ex2_poly: relative error within 2e-7 over the whole float32 exponent range", "[models][selective_scan]") {
  double worst = 0;
  float worst_x = 0;
  float prev = 0;
  int64_t decreasing = 0;
  // Every multiple of 2^-12 in [-126, 126] (about a million points, each fraction f covered finely),
  // in order, so the check of monotonicity spans the seams where round(x) steps.
  for (int64_t i = -126 * 4096; i <= 126 * 4096; ++i) {
    const float x = static_cast<float>(i) / 4096.f;
    const float y = ex2_poly(x);
    if (y < prev) ++decreasing;
    prev = y;
    if (const double r = rel_error(x); r > worst) worst = r, worst_x = x;
  }
  for (int j = -126; j < 126; ++j) {  // the 64 floats either side of each seam j + 0.5 (the worst f)
    float lo = j + 0.5f, hi = lo;
    for (int k = 0; k < 64; ++k, lo = std::nextafter(lo, -200.f), hi = std::nextafter(hi, 200.f))
      for (float x : {lo, hi})
        if (const double r = rel_error(x); r > worst) worst = r, worst_x = x;
  }
  std::mt19937 gen(7);
  std::uniform_int_distribution<uint32_t> bits(0, 0xFFFFFFFFu);
  for (int i = 0; i < 1000000; ++i) {  // random float32 bit patterns inside the range
    uint32_t b = bits(gen);
    float x;
    std::memcpy(&x, &b, sizeof x);
    if (!(std::fabs(x) <= 126.f)) continue;
    if (const double r = rel_error(x); r > worst) worst = r, worst_x = x;
  }
  CAPTURE(worst, worst_x);
  CHECK(worst < 2e-7);  // 1.66e-7 here, next to a seam j + 0.5
  CHECK(decreasing == 0);
}

TEST_CASE("ex2_poly: integers give exact powers of two", "[models][selective_scan]") {
  for (int k = -126; k <= 126; ++k) {
    CAPTURE(k);
    CHECK(ex2_poly(static_cast<float>(k)) == std::ldexp(1.f, k));
  }
  CHECK(ex2_poly(0.5f) == Approx(std::sqrt(2.0)).epsilon(2e-7));
  CHECK(ex2_poly(-0.5f) == Approx(std::sqrt(0.5)).epsilon(2e-7));
}

TEST_CASE("ex2_poly: outside [-126, 126] clamps to 2^-126 and 2^126", "[models][selective_scan]") {
  const float inf = std::numeric_limits<float>::infinity();
  for (float x : {-126.f, -126.5f, -149.f, -1e30f, -inf}) {
    CAPTURE(x);
    CHECK(ex2_poly(x) == std::ldexp(1.f, -126));  // a decay of ~1e-38 where the exact one is smaller
  }
  for (float x : {126.f, 126.5f, 128.f, 1e30f, inf}) {
    CAPTURE(x);
    CHECK(ex2_poly(x) == std::ldexp(1.f, 126));
  }
  // fmaxf returns its non-NaN operand; in the scan a NaN dt also makes dt * u * B NaN, so the state
  // still turns NaN (and the learner's non-finite guard fires).
  CHECK(ex2_poly(std::numeric_limits<float>::quiet_NaN()) == std::ldexp(1.f, -126));
}
