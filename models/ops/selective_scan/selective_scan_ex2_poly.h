#pragma once
// 2^x on the FMA pipe, for the CUDA backward's decays (scan_decay<true> in selective_scan_device.cuh):
// x = j + f with j = round(x) read from the mantissa of x + 1.5 * 2^23, a degree-5 fit of 2^f on
// [-0.5, 0.5] (float32 relative error 1.7e-7, about ex2.approx's, and exactly 1 at x = 0), and j added
// to the exponent bits. The clamp keeps the exponent field in range: 2^-126 stands in for anything
// smaller (-inf and NaN included: fmaxf returns its non-NaN operand), 2^126 for anything larger. A host
// build of the same code is what tests/models/selective_scan_ex2_poly_test.cpp checks: CI has no GPU,
// and fmaf and the integer steps round the same on both.
#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__CUDACC__)
#define MDQN_SCAN_HOST_DEVICE __host__ __device__ __forceinline__
#else
#define MDQN_SCAN_HOST_DEVICE inline
#endif

namespace mdqn::ops::detail {

// A float's bits as another 4-byte type: memcpy, which nvcc turns into a register move as the host
// compilers do.
template <class To, class From>
MDQN_SCAN_HOST_DEVICE To bit_cast4(From v) {
  static_assert(sizeof(To) == 4 && sizeof(From) == 4, "4-byte types only");
  To r;
  memcpy(&r, &v, 4);
  return r;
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
  // j (the low mantissa bits of t) into the exponent field; unsigned, so j < 0 wraps as intended.
  return bit_cast4<float>(bit_cast4<uint32_t>(q) + (bit_cast4<uint32_t>(t) << 23));
}

}  // namespace mdqn::ops::detail
