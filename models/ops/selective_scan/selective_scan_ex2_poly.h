#pragma once
// 2^x on the FMA pipe, for the states the CUDA rows forward takes off the SFU (selective_scan_rows.cuh,
// kPoly): x = j + f with j = round(x) read from the mantissa of x + 1.5 * 2^23, a degree-5 fit of 2^f
// on [-0.5, 0.5] (float32 relative error 1.7e-7, about ex2.approx's), and j added to the exponent
// bits. The clamp keeps the exponent field in range: 2^-126 stands in for anything smaller (-inf and
// NaN included: fmaxf returns its non-NaN operand), 2^126 for anything larger. A host build of the same
// code is what tests/models/selective_scan_ex2_poly_test.cpp checks: CI has no GPU, and fmaf and the
// integer steps round the same on both.
#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__CUDACC__)
#define MDQN_SCAN_HOST_DEVICE __host__ __device__ __forceinline__
#else
#define MDQN_SCAN_HOST_DEVICE inline
#endif

namespace mdqn::ops::detail {

MDQN_SCAN_HOST_DEVICE uint32_t float_bits(float v) {
#if defined(__CUDA_ARCH__)
  return __float_as_uint(v);
#else
  uint32_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
#endif
}

MDQN_SCAN_HOST_DEVICE float bits_float(uint32_t b) {
#if defined(__CUDA_ARCH__)
  return __uint_as_float(b);
#else
  float v;
  std::memcpy(&v, &b, sizeof v);
  return v;
#endif
}

MDQN_SCAN_HOST_DEVICE float ex2_poly(float x) {
  x = fminf(fmaxf(x, -126.f), 126.f);
  const float t = x + 12582912.f;
  const float f = x - (t - 12582912.f);
  float q = fmaf(0.001326472731307149f, f, 0.009671512991189957f);
  q = fmaf(q, f, 0.05550733581185341f);
  q = fmaf(q, f, 0.24022242426872253f);
  q = fmaf(q, f, 0.6931470036506653f);
  q = fmaf(q, f, 1.f);
  return bits_float(float_bits(q) + (float_bits(t) << 23));  // unsigned: j < 0 wraps as intended
}

}  // namespace mdqn::ops::detail
