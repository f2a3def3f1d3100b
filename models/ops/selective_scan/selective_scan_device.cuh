#pragma once
// Device helpers shared by the selective-scan CUDA kernels (selective_scan_kernel.cuh's forward, the
// backward, the chunked forward): the vector-mask bits, register-tile sizes, the decay, softplus and
// sigmoid, row sums and the lanes' share of a row's steps, sequence loads, row pointers and L2
// prefetches.
#if !defined(MDQN_CUDA_HOST_EMULATION)  // tests/models/cuda_host_emulation.h stands in for CUDA
#include <cuda_runtime.h>
#endif

#include <cstdint>

#include "models/ops/selective_scan/selective_scan_cuda.h"
#include "models/ops/selective_scan/selective_scan_ex2_poly.h"
#include "models/ops/selective_scan/selective_scan_params.h"

namespace mdqn::ops::cuda::detail {

constexpr float kLog2e = 1.4426950408889634f;
constexpr int kVecU = 1, kVecDelta = 2, kVecZ = 4, kVecB = 8, kVecC = 16, kVecDout = 32, kVecOut = 64;

// Must agree with scan_geometry(): 8-float register tiles (16 at S = 8), about 124 registers in the
// backward at S = 1, so two 256-thread blocks fit an SM.
__host__ __device__ constexpr int chunk_for(int S) { return S >= 4 ? 2 : 8 / S; }
// The forward keeps fewer steps in flight than the backward: fewer registers, more resident warps.
__host__ __device__ constexpr int fwd_chunk_for(int S) { return S >= 4 ? 2 : 8 / S; }

// A step's decay exp2(dt A log2e): the forward's output pass takes the SFU's exp2f; the backward
// (its checkpoint pass and its gradient pass, which must agree) takes ex2_poly (kPoly), whose error
// vanishes as the argument goes to 0 (its constant term is 1, its slope within 3e-7 of ln 2), so a
// slowly decaying state (a near 1, memory of 1 / (1 - a) steps) does not gather a per-step bias over
// its memory. With exp2f (2 ulp) the backward's gradient errors at L = 4097 were 5-35x the CPU float32
// op's; with ex2_poly they are at or below it, for 0-3% more time (docs/performance.md).
template <bool kPoly>
__device__ __forceinline__ float scan_decay(float x) {
  if constexpr (kPoly) return ops::detail::ex2_poly(x);
  else return exp2f(x);
}

__device__ __forceinline__ float softplus_f(float x) { return x <= 20.f ? log1pf(expf(x)) : x; }
__device__ __forceinline__ float sigmoid_f(float x) { return 1.f / (1.f + expf(-x)); }

// Sum over the W lanes of a row; every lane gets the total. Fixed butterfly order: deterministic.
template <int W>
__device__ __forceinline__ float row_sum(float v) {
#pragma unroll
  for (int off = W / 2; off > 0; off >>= 1) v += __shfl_xor_sync(0xffffffffu, v, off);
  return v;
}

// KT steps of a time-unit-stride row from t0, zero past L; 16-byte loads when the row is aligned.
template <int KT>
__device__ __forceinline__ void load_seq(const float* __restrict__ base, int64_t stride, int64_t t0, int64_t L,
                                         bool vec, float (&v)[KT]) {
  if constexpr (KT % 4 == 0) {
    if (vec && t0 + KT <= L) {
      const float4* q = reinterpret_cast<const float4*>(base + t0);
#pragma unroll
      for (int j = 0; j < KT / 4; ++j) {
        const float4 x = q[j];
        v[4 * j] = x.x, v[4 * j + 1] = x.y, v[4 * j + 2] = x.z, v[4 * j + 3] = x.w;
      }
      return;
    }
  }
#pragma unroll
  for (int k = 0; k < KT; ++k) v[k] = (t0 + k < L) ? base[(t0 + k) * stride] : 0.f;
}

// Per-step work of a row (softplus, gate, loads and stores of u / delta / z / out) is spread over its
// lanes instead of repeated on each: lane `lane` owns steps step_of<W, KT>(lane, j), j < per_lane<W, KT>.
// With W > KT the lanes >= KT duplicate lanes < KT (same instruction, no extra issue), and only
// owner_lane() stores.
template <int W, int KT>
__host__ __device__ constexpr int per_lane() { return KT > W ? KT / W : 1; }
template <int W, int KT>
__device__ __forceinline__ int step_of(int lane, int j) {
  constexpr int kOwners = KT / per_lane<W, KT>();
  return (lane % kOwners) * per_lane<W, KT>() + j;
}
template <int W, int KT>
__device__ __forceinline__ bool owner_lane(int lane) { return lane < KT / per_lane<W, KT>(); }

// Sums v[k] over the row's W lanes and leaves the sum of step step_of(lane, j) in v[j]: a butterfly
// while the lane count exceeds KT, then recursive halving, about one shuffle per step instead of
// log2(W). Fixed order, so deterministic.
template <int W, int KT>
__device__ __forceinline__ void reduce_scatter(float (&v)[KT], int lane) {
#pragma unroll
  for (int o = W / 2; o >= KT; o /= 2) {
#pragma unroll
    for (int k = 0; k < KT; ++k) v[k] += __shfl_xor_sync(0xffffffffu, v[k], o);
  }
  constexpr int kTop = (W < KT ? W : KT) / 2;
#pragma unroll
  for (int o = kTop, m = KT; o >= 1; o /= 2, m /= 2) {
    const bool upper = lane & o;
#pragma unroll
    for (int i = 0; i < m / 2; ++i) {
      const float send = upper ? v[i] : v[i + m / 2];
      const float keep = upper ? v[i + m / 2] : v[i];
      v[i] = keep + __shfl_xor_sync(0xffffffffu, send, o);
    }
  }
}

__device__ __forceinline__ const float* fptr(const void* p) { return static_cast<const float*>(p); }

// The forward's pointers for row (b, d): its u, delta, z (null when absent) and out rows, and the
// B and C of its batch and group g (each (dstate, seqlen) through the params' strides).
struct FwdRowPtrs {
  const float* u;
  const float* dl;
  const float* z;
  float* out;
  const float* Bg;
  const float* Cg;
};
__device__ __forceinline__ FwdRowPtrs fwd_row_ptrs(const SelectiveScanParams& p, int64_t b, int64_t d, int64_t g) {
  FwdRowPtrs r;
  r.u = fptr(p.u_ptr) + b * p.u_batch_stride + d * p.u_d_stride;
  r.dl = fptr(p.delta_ptr) + b * p.delta_batch_stride + d * p.delta_d_stride;
  r.z = p.z_ptr ? fptr(p.z_ptr) + b * p.z_batch_stride + d * p.z_d_stride : nullptr;
  r.out = static_cast<float*>(p.out_ptr) + b * p.out_batch_stride + d * p.out_d_stride;
  r.Bg = fptr(p.B_ptr) + b * p.B_batch_stride + g * p.B_group_stride;
  r.Cg = fptr(p.C_ptr) + b * p.C_batch_stride + g * p.C_group_stride;
  return r;
}

// A row's chunks are processed one after another, so without help each chunk waits a full DRAM
// round trip for its loads; asking L2 for the data kAhead chunks early turns that into an L2 hit.
constexpr int kAhead = 4;
#if !defined(MDQN_CUDA_HOST_EMULATION)
__device__ __forceinline__ void prefetch_l2(const float* q) { asm volatile("prefetch.global.L2 [%0];" ::"l"(q)); }
#endif

}  // namespace mdqn::ops::cuda::detail
