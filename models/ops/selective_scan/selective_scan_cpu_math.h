// Scalar lane math of the fused CPU scan's generic loops, written without library calls or branches
// so loops over N lanes vectorise; compiled once per ISA inside its namespace, like the kernel.
#pragma once
#ifndef MDQN_CPU_ISA_NS
#error "define MDQN_CPU_ISA_NS before including selective_scan_cpu_math.h"
#endif
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace mdqn::ops::cpu::MDQN_CPU_ISA_NS {
namespace {

// Cephes-style expf: range reduction to [-ln2/2, ln2/2] and a degree-6 polynomial, written without
// library calls or branches so the N-lane loops vectorise (std::exp would not). About 2 ulp.
inline float exp_lane(float x) {
  // max(-87, x) with the constant first maps NaN to -87, so the int conversion below never sees a
  // NaN (undefined behaviour); the NaN is put back by the select at the end.
  const float xc = std::min(std::max(-87.0f, x), 88.0f);
  const float t = xc * 1.44269504088896341f + 0.5f;
#if defined(__SSE4_1__)
  const float fi = std::floor(t);  // one roundps; GCC does not vectorise the trick below with AVX2
#else
  float fi = static_cast<float>(static_cast<int32_t>(t));
  fi -= static_cast<float>(fi > t);  // truncation -> floor, as arithmetic so GCC if-converts it
#endif
  float r = xc - fi * 0.693359375f;
  r = r + fi * 2.12194440e-4f;
  float poly = 1.9875691500e-4f;
  poly = poly * r + 1.3981999507e-3f;
  poly = poly * r + 8.3334519073e-3f;
  poly = poly * r + 4.1665795894e-2f;
  poly = poly * r + 1.6666665459e-1f;
  poly = poly * r + 5.0000001201e-1f;
  poly = poly * (r * r) + r + 1.0f;
  const int32_t bits = (static_cast<int32_t>(fi) + 127) << 23;
  float scale;
  std::memcpy(&scale, &bits, sizeof(scale));
  const float y = poly * scale * static_cast<float>(x >= -87.0f);  // exact 0 below the float range
  return x == x ? y : x;  // NaN in, NaN out: a diverged member must stay visibly non-finite
}
// Cephes-style logf for positive normal x: mantissa in [sqrt(1/2), sqrt(2)) and a degree-8
// polynomial; selects instead of branches so it vectorises like exp_lane.
inline float log_lane(float x) {
  int32_t bits;
  std::memcpy(&bits, &x, sizeof(bits));
  const int32_t mbits = (bits & 0x007fffff) | 0x3f000000;
  float m;
  std::memcpy(&m, &mbits, sizeof(m));  // [0.5, 1)
  const float small = static_cast<float>(m < 0.707106781186547524f);
  const float e = static_cast<float>(((bits >> 23) & 0xff) - 126) - small;
  m = m + m * small - 1.0f;
  const float z = m * m;
  float y = 7.0376836292e-2f;
  y = y * m - 1.1514610310e-1f;
  y = y * m + 1.1676998740e-1f;
  y = y * m - 1.2420140846e-1f;
  y = y * m + 1.4249322787e-1f;
  y = y * m - 1.6668057665e-1f;
  y = y * m + 2.0000714765e-1f;
  y = y * m - 2.4999993993e-1f;
  y = y * m + 3.3333331174e-1f;
  y = y * m * z - 2.12194440e-4f * e - 0.5f * z;
  return m + y + 0.693359375f * e;
}
// log1p(x) for x in [0, 1] as log(u) * x / (u - 1), u = 1 + x: exact where u rounds to 1.
inline float log1p_lane(float x) {
  const float u = 1.0f + x, d = u - 1.0f;
  return d == 0.0f ? x : log_lane(u) * (x / d);
}
// PyTorch's softplus (beta 1, threshold 20) in the overflow-free form max(x, 0) + log1p(exp(-|x|)).
// softplus(x) given e = exp(-|x|): softplus_lane and softplus_sigmoid_lane share it, so their
// softplus values have the same bits.
inline float softplus_from_exp(float x, float e) {
  const float v = std::max(x, 0.0f) + log1p_lane(e);
  return x > 20.0f ? x : v;
}
inline float softplus_lane(float x) { return softplus_from_exp(x, exp_lane(-std::abs(x))); }
inline float sigmoid_lane(float x) { return 1.0f / (1.0f + exp_lane(-x)); }
// softplus(x) as softplus_lane and sigmoid(x), its derivative, from one shared exp(-|x|): the
// backward needs both for every step. The sigmoid is 1 above the identity threshold 20.
inline void softplus_sigmoid_lane(float x, float& sp, float& sg) {
  const float e = exp_lane(-std::abs(x));
  const float s = 1.0f / (1.0f + e);
  sp = softplus_from_exp(x, e);
  sg = x > 20.0f ? 1.0f : (x >= 0.0f ? s : e * s);
}

// Double is the gradcheck path: accuracy over speed.
inline double exp_lane(double x) { return std::exp(x); }
inline double softplus_lane(double x) { return x <= 20.0 ? std::log1p(std::exp(x)) : x; }
inline double sigmoid_lane(double x) { return 1.0 / (1.0 + std::exp(-x)); }
inline void softplus_sigmoid_lane(double x, double& sp, double& sg) {
  sp = softplus_lane(x);
  sg = x > 20.0 ? 1.0 : sigmoid_lane(x);
}

// Eight independent partial sums: vectorises without -ffast-math, and the fixed order keeps the
// result bit-reproducible run to run.
template <typename T>
inline T lane_sum(const T* x, int64_t n) {
  T acc[8] = {T(0), T(0), T(0), T(0), T(0), T(0), T(0), T(0)};
  int64_t i = 0;
  for (; i + 8 <= n; i += 8)
    for (int j = 0; j < 8; ++j) acc[j] += x[i + j];
  for (int j = 0; i < n; ++i, ++j) acc[j] += x[i];
  return ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
}

}  // namespace
}  // namespace mdqn::ops::cpu::MDQN_CPU_ISA_NS
