// Register-resident row kernels of the fused CPU scan for float32 with N a multiple of 8 (N <= 64),
// included by selective_scan_cpu_fwd_task.h inside its per-ISA namespace. One (batch, channel) row
// keeps its N states, and in the backward its N adjoints and dA sums, in NV = N / 8 eight-lane
// vectors for the whole sequence, instead of re-loading them from memory on every step. The
// generic loops spent most of their time on spills and 4-iteration loop overhead at N = 32 (perf).
// GCC/Clang vector extensions keep this portable: eight lanes are one ymm register in the AVX2
// copy and two xmm registers in the baseline one. Like the kernel, compiled once per ISA inside
// that ISA's namespace (internal linkage), so the AVX2 copy never stands in for the baseline one.
#pragma once
#ifndef MDQN_CPU_ISA_NS
#error "define MDQN_CPU_ISA_NS before including selective_scan_cpu_rows.h"
#endif
#if defined(__GNUC__)
#define MDQN_SCAN_HAVE_ROWS 1

#include <cstdint>
#include <cstring>
#include <type_traits>

// Eight-lane values cross only internal inline functions, so GCC's note on the baseline copy that
// their ABI differs from an AVX build's is moot. GCC emits it even under a pragma; models/CMakeLists.txt
// passes -Wno-psabi for selective_scan_cpu_default.cpp, the one baseline includer.

namespace mdqn::ops::cpu::MDQN_CPU_ISA_NS {
namespace {
namespace rows {

typedef float v8f __attribute__((vector_size(32)));
typedef uint32_t v8u __attribute__((vector_size(32)));

inline v8f load8(const float* p) {
  v8f v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
inline void store8(float* p, v8f v) { std::memcpy(p, &v, sizeof(v)); }
inline v8f splat(float x) { return v8f{x, x, x, x, x, x, x, x}; }
// max/min with maxps/minps semantics (the second operand where either is NaN). GCC lowers the
// portable select to a compare and a blend, twice the instructions, hence the AVX builtins.
#if defined(__AVX__)
inline v8f vmax(v8f a, v8f b) { return __builtin_ia32_maxps256(a, b); }
inline v8f vmin(v8f a, v8f b) { return __builtin_ia32_minps256(a, b); }
#else
inline v8f vmax(v8f a, v8f b) { return a > b ? a : b; }
inline v8f vmin(v8f a, v8f b) { return a < b ? a : b; }
#endif

// Fixed-order sum of the eight lanes (the same bits run to run).
inline float hsum(v8f v) {
  typedef float v4f __attribute__((vector_size(16)));
  const v4f lo = __builtin_shufflevector(v, v, 0, 1, 2, 3), hi = __builtin_shufflevector(v, v, 4, 5, 6, 7);
  const v4f s = lo + hi;
  return (s[0] + s[2]) + (s[1] + s[3]);
}

// 2^x: round to nearest with the 1.5 * 2^23 trick (which also leaves the integer in the low mantissa
// bits), a degree-5 fit of 2^r on [-0.5, 0.5] (2.4e-7 relative error evaluated in float32, about
// 2 ulp, like the natural-exp lane of the generic kernel), and the integer added to the exponent
// field. Clamped to [-125, 127] so the exponent stays normal: below -125 it gives 2^-125 (2.4e-38),
// not 0. Dropping the exact-zero mask freed a register at N = 32 (spills): forward 2.37 -> 2.26 ms.
inline v8f exp2_v8(v8f x) {
  const v8f magic = splat(12582912.0f);
  const v8f xc = vmin(vmax(x, splat(-125.0f)), splat(127.0f));
  const v8f t = xc + magic;
  const v8f fi = t - magic;
  const v8f r = xc - fi;
  v8f p = splat(1.32764515e-3f);
  p = p * r + splat(9.67554096e-3f);
  p = p * r + splat(5.55071346e-2f);
  p = p * r + splat(2.40221202e-1f);
  p = p * r + splat(6.93146944e-1f);
  p = p * r + splat(1.00000012f);
  const v8u n = (v8u)t - (v8u)magic;  // unsigned: the shift of a negative integer stays defined
  return (v8f)((v8u)p + (n << 23));
}

constexpr float kLog2e = 1.44269504088896341f;

// Forward of one row: h_t = exp(dt_t A) h_{t-1} + dt_t u_t B_t and ys[t] = sum_n h_t C_t (before D
// and the gate). Bt, Ct are (L, N) tiles; Ad is A's row. With kSave (backward pass 1) it also keeps
// the decays a_t and states h_t in (L, N) tiles for the reverse pass; ys is then needed for dz.
// kOut picks which ys are computed: every step, only the last (same bits as the full pass gives
// there), or none (a backward that needs no y, or reads the forward's saved pre-gate y).
enum Outputs : int { kNoOutput = 0, kLastOutput = 1, kEveryOutput = 2 };
template <int NV, bool kSave, int kOut = kEveryOutput>
void scan_row(const float* Ad, const float* Bt, const float* Ct, const float* dt, const float* u, int64_t L,
              float* a, float* hs, float* ys) {
  constexpr int N = 8 * NV;
  v8f A2[NV], h[NV];
  for (int k = 0; k < NV; ++k) {
    A2[k] = load8(Ad + 8 * k) * splat(kLog2e);
    h[k] = splat(0.0f);
  }
  for (int64_t t = 0; t < L; ++t) {
    const v8f dtv = splat(dt[t]), dtu = splat(dt[t] * u[t]);
    const float* Bn = Bt + t * N;
    const float* Cn = Ct + t * N;
    v8f acc = splat(0.0f);
    for (int k = 0; k < NV; ++k) {
      const v8f at = exp2_v8(dtv * A2[k]);
      h[k] = at * h[k] + dtu * load8(Bn + 8 * k);
      if constexpr (kSave) {
        store8(a + t * N + 8 * k, at);
        store8(hs + t * N + 8 * k, h[k]);
      }
      if constexpr (kOut == kEveryOutput) acc = h[k] * load8(Cn + 8 * k) + acc;
    }
    if constexpr (kOut == kEveryOutput) ys[t] = hsum(acc);
  }
  if constexpr (kOut == kLastOutput) {
    const float* Cn = Ct + (L - 1) * N;
    v8f acc = splat(0.0f);
    for (int k = 0; k < NV; ++k) acc = h[k] * load8(Cn + 8 * k) + acc;
    ys[L - 1] = hsum(acc);
  }
}

// Backward pass 2 of one row, last step to first: lam_t = dy_t C_t + a_{t+1} lam_{t+1}; per step
// s1[t] = sum_n lam B and s2[t] = sum_n A lam a_t h_{t-1}; dA += dt lam a_t h_{t-1} (returned in
// dA, N floats), and the row's share of dB_t += lam dt u, dC_t += dy h_t added into the tiles.
// kLastOnly: dy_t = 0 before the last step, so those steps skip the dy C and dy h terms (dC stays 0).
template <int NV, bool kLastOnly = false>
void bwd_reverse_row(const float* Ad, const float* Bt, const float* Ct, const float* a, const float* hs,
                     const float* dt, const float* u, const float* dys, int64_t L, float* dBt, float* dCt, float* s1,
                     float* s2, float* dA) {
  constexpr int N = 8 * NV;
  v8f lam[NV], dAv[NV];
  for (int k = 0; k < NV; ++k) {
    lam[k] = splat(0.0f);
    dAv[k] = splat(0.0f);
  }
  // One step, with "is there a step after / before this one" fixed at compile time so the lane
  // loop has no branches: the first and last steps are peeled off the loop below.
  auto step = [&](int64_t t, auto has_next, auto has_prev) {
    constexpr bool kNext = decltype(has_next)::value, kPrev = decltype(has_prev)::value;
    constexpr bool kNoDy = kLastOnly && kNext;  // every step but the last
    const v8f dy = splat(dys[t]), dtv = splat(dt[t]), dtu = splat(dt[t] * u[t]);
    const float* Bn = Bt + t * N;
    const float* Cn = Ct + t * N;
    const float* an = kNext ? a + (t + 1) * N : a;
    const float* at = a + t * N;
    const float* hp = kPrev ? hs + (t - 1) * N : hs;
    const float* ht = hs + t * N;
    float* dBn = dBt + t * N;
    float* dCn = dCt + t * N;
    v8f acc1 = splat(0.0f), acc2 = splat(0.0f);
    for (int k = 0; k < NV; ++k) {
      if constexpr (kNoDy) {
        lam[k] = load8(an + 8 * k) * lam[k];
      } else if constexpr (kNext) {
        lam[k] = load8(an + 8 * k) * lam[k] + dy * load8(Cn + 8 * k);
      } else {
        lam[k] = dy * load8(Cn + 8 * k);
      }
      acc1 = lam[k] * load8(Bn + 8 * k) + acc1;
      if constexpr (kPrev) {
        const v8f la = lam[k] * load8(at + 8 * k) * load8(hp + 8 * k);
        acc2 = load8(Ad + 8 * k) * la + acc2;
        dAv[k] = dtv * la + dAv[k];
      }
      store8(dBn + 8 * k, lam[k] * dtu + load8(dBn + 8 * k));
      if constexpr (!kNoDy) store8(dCn + 8 * k, dy * load8(ht + 8 * k) + load8(dCn + 8 * k));
    }
    s1[t] = hsum(acc1);
    s2[t] = hsum(acc2);
  };
  const std::true_type yes;
  const std::false_type no;
  if (L == 1) {
    step(0, no, no);
  } else {
    step(L - 1, no, yes);
    for (int64_t t = L - 2; t >= 1; --t) step(t, yes, yes);
    step(0, yes, no);
  }
  for (int k = 0; k < NV; ++k) store8(dA + 8 * k, dAv[k]);
}

// Calls f(std::integral_constant<int, N / 8>) for N = 8, 16, ..., 64; false for any other N.
template <int NV, class F>
void call_with_nv(int64_t nv, F& f) {
  if constexpr (NV <= 8) {
    if (nv == NV) {
      f(std::integral_constant<int, NV>{});
    } else {
      call_with_nv<NV + 1>(nv, f);
    }
  }
}
template <class F>
bool with_nv(int64_t N, F&& f) {
  if (N % 8 != 0 || N < 8 || N > 64) return false;
  call_with_nv<1>(N / 8, f);
  return true;
}

}  // namespace rows
}  // namespace
}  // namespace mdqn::ops::cpu::MDQN_CPU_ISA_NS
#endif  // __GNUC__
