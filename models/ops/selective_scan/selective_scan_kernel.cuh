#pragma once
// Selective-scan CUDA kernels, float32 (no time-parallel block scan at these lengths). A (batch, channel)
// row is `W` lanes of one warp, each lane owning S of the N states; time runs sequentially through
// register tiles of KT steps, so a long sequence is a chain of KT-step chunks with the state carried
// in registers. y sums over N with warp shuffles.
// This header: the forward kernel (its helpers: selective_scan_device.cuh); the backward is
// selective_scan_bwd_kernel.cuh.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "models/ops/selective_scan/selective_scan_device.cuh"

namespace mdqn::ops::cuda::detail {

// Forward in KT-step chunks, or (kCheckpoint) the backward's checkpoint pass: no output, the state
// entering chunk c >= 1 goes to states[((b * dim + d) * (n_chunks - 1) + c - 1) * N + n].
// Four resident blocks (32 warps per SM) where 64 registers suffice without spills (ptxas, sm_90:
// 1 or 2 states per lane and at least 4 lanes): at RL sizes the kernel waits on memory, and more
// warps hide more of it. The others spilled at 64 (4 states: 104 bytes) and keep three.
// The checkpoint pass takes the backward's decay (scan_decay<true>), so its states match the recompute.
template <int W, int S, int KT, bool kCheckpoint>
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
        h[s] = scan_decay<kCheckpoint>(q.x * A2[s]) * h[s] + q.y * (Bv[s][k] * Bmask[s]);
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
