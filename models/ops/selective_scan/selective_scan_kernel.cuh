#pragma once
// Selective-scan CUDA kernels, float32 (spec §5.9: no time-parallel block scan). A (batch, channel)
// row is `W` lanes of one warp, each lane owning S of the N states; time runs sequentially through
// register tiles of KT steps, so a long sequence is a chain of KT-step chunks with the state carried
// in registers. y sums over N with warp shuffles.
// This header: the shared helpers and the forward kernel; the backward is selective_scan_bwd_kernel.cuh.
#if !defined(MDQN_CUDA_HOST_EMULATION)  // tests/models/cuda_host_emulation.h stands in for CUDA
#include <cuda_runtime.h>
#endif

#include <cstdint>
#include <stdexcept>
#include <string>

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

// A step's decay exp2(dt A log2e). kPoly: ex2_poly, whose error vanishes as the argument goes to 0
// (its constant term is 1, its slope within 3e-7 of ln 2), so a slowly decaying state (a near 1,
// memory of 1 / (1 - a) steps) does not gather a per-step bias over its memory; the SFU's exp2f
// (2 ulp) did, by up to 35x the CPU float32 op's gradient error at L = 4097 (docs/performance.md).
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
__device__ __forceinline__ void prefetch_l1(const float* q) { asm volatile("prefetch.global.L1 [%0];" ::"l"(q)); }
#endif

// Forward in KT-step chunks, or (kCheckpoint) the backward's checkpoint pass: no output, the state
// entering chunk c >= 1 goes to states[((b * dim + d) * (n_chunks - 1) + c - 1) * N + n].
// Four resident blocks (32 warps per SM) where 64 registers suffice without spills (ptxas, sm_90:
// 1 or 2 states per lane and at least 4 lanes): at RL sizes the kernel waits on memory, and more
// warps hide more of it. The others spilled at 64 (4 states: 104 bytes) and keep three.
// kPolyDecay: the decay of scan_decay<true> (the backward's checkpoint pass, matching its recompute).
template <int W, int S, int KT, bool kCheckpoint, bool kPolyDecay = false>
__global__ void __launch_bounds__(kScanThreads, (S <= 2 && W >= 4) ? 4 : 3)
    scan_fwd_kernel(const SelectiveScanParams p, int vec, float* __restrict__ states, int64_t n_chunks) {
  constexpr int kRows = kScanThreads / W, kPer = per_lane<W, KT>();
  __shared__ float2 bc[kRows][KT];  // (dt, dt * u) of each step, broadcast to the row's lanes
  const int lane = threadIdx.x % W, rib = threadIdx.x / W;
  const int64_t row = static_cast<int64_t>(blockIdx.x) * kRows + rib;
  // Rows past the end still run (clamped to row 0) so that every lane reaches the shuffles.
  const bool row_ok = row < p.batch * p.dim;
  const int64_t b = row_ok ? row / p.dim : 0, d = row_ok ? row % p.dim : 0;
  const int64_t g = d / p.dim_per_group, L = p.seqlen;
  const FwdRowPtrs rp = fwd_row_ptrs(p, b, d, g);
  const float *u = rp.u, *dl = rp.dl, *z = rp.z, *Bg = rp.Bg, *Cg = rp.Cg;
  float* out = rp.out;
  float A2[S], Bmask[S];
  const float* Brow[S];
  const float* Crow[S];
#pragma unroll
  for (int s = 0; s < S; ++s) {
    const int n = lane + s * W;
    const bool n_ok = n < p.dstate;
    const int nn = n_ok ? n : 0;
    A2[s] = n_ok ? fptr(p.A_ptr)[d * p.A_d_stride + nn * p.A_n_stride] * kLog2e : 0.f;
    Bmask[s] = n_ok ? 1.f : 0.f;
    Brow[s] = Bg + nn * p.B_n_stride;
    Crow[s] = Cg + nn * p.C_n_stride;
  }
  const float Dd = p.D_ptr ? fptr(p.D_ptr)[d * p.D_stride] : 0.f;
  const float bias = p.delta_bias_ptr ? fptr(p.delta_bias_ptr)[d * p.delta_bias_stride] : 0.f;
  float h[S];
#pragma unroll
  for (int s = 0; s < S; ++s) h[s] = 0.f;

  for (int64_t c = 0; c < n_chunks; ++c) {
    const int64_t t0 = c * KT;
    if constexpr (kCheckpoint) {
      if (c > 0 && row_ok) {
#pragma unroll
        for (int s = 0; s < S; ++s)
          if (lane + s * W < p.dstate) states[(row * (n_chunks - 1) + c - 1) * p.dstate + lane + s * W] = h[s];
      }
    }
    if (t0 + kAhead * KT < L) {
      const int64_t tp = t0 + kAhead * KT;
#pragma unroll
      for (int s = 0; s < S; ++s) {
        prefetch_l2(Brow[s] + tp * p.B_l_stride);
        if constexpr (!kCheckpoint) prefetch_l2(Crow[s] + tp * p.C_l_stride);
      }
      const int64_t tl = tp + step_of<W, KT>(lane, 0) < L ? tp + step_of<W, KT>(lane, 0) : tp;
      prefetch_l2(u + tl * p.u_l_stride);
      prefetch_l2(dl + tl * p.delta_l_stride);
      if (z && !kCheckpoint) prefetch_l2(z + tl * p.z_l_stride);
    }
    // Every global load of the chunk is issued before the first use of any: B, C, u, delta and z
    // arrive in one memory round trip. At RL sizes a row is one chunk, so otherwise each of three
    // dependent phases (u/delta, then B/C after the barrier, then z after the reduction) waited its
    // own round trip.
    float Bv[S][KT], Cv[S][KT], acc[KT];
#pragma unroll
    for (int s = 0; s < S; ++s) {
      load_seq<KT>(Brow[s], p.B_l_stride, t0, L, vec & kVecB, Bv[s]);
      if constexpr (!kCheckpoint) load_seq<KT>(Crow[s], p.C_l_stride, t0, L, vec & kVecC, Cv[s]);
    }
    float uo[kPer], dto[kPer], zo[kPer];
#pragma unroll
    for (int j = 0; j < kPer; ++j) {
      const int64_t t = t0 + step_of<W, KT>(lane, j);
      const bool ok = t < L;
      uo[j] = ok ? u[t * p.u_l_stride] : 0.f;
      dto[j] = ok ? dl[t * p.delta_l_stride] : 0.f;
      zo[j] = 0.f;
      if constexpr (!kCheckpoint) zo[j] = z && ok ? z[t * p.z_l_stride] : 0.f;
    }
    __syncwarp();  // the previous chunk's reads of bc are done
#pragma unroll
    for (int j = 0; j < kPer; ++j) {
      float dt = dto[j] + bias;
      if (p.delta_softplus) dt = softplus_f(dt);
      bc[rib][step_of<W, KT>(lane, j)] = make_float2(dt, dt * uo[j]);
    }
    __syncwarp();
#pragma unroll
    for (int k = 0; k < KT; ++k) {
      acc[k] = 0.f;
      if (t0 + k >= L) continue;  // uniform over the grid: every row shares t0
      const float2 q = bc[rib][k];
#pragma unroll
      for (int s = 0; s < S; ++s) {
        h[s] = scan_decay<kPolyDecay>(q.x * A2[s]) * h[s] + q.y * (Bv[s][k] * Bmask[s]);
        if constexpr (!kCheckpoint) acc[k] += Cv[s][k] * h[s];
      }
    }
    if constexpr (!kCheckpoint) {
      reduce_scatter<W, KT>(acc, lane);
#pragma unroll
      for (int j = 0; j < kPer; ++j) {
        const int64_t t = t0 + step_of<W, KT>(lane, j);
        if (!row_ok || !owner_lane<W, KT>(lane) || t >= L) continue;
        float y = acc[j] + Dd * uo[j];
        if (z) y *= zo[j] * sigmoid_f(zo[j]);
        out[t * p.out_l_stride] = y;
      }
    }
  }
}

}  // namespace mdqn::ops::cuda::detail
