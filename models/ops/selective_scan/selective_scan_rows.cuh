#pragma once
// Wide long-sequence forward of the float32 selective scan: one thread per (batch, channel) row,
// holding all of its N <= kN states in registers and walking time sequentially. It does the least
// arithmetic per (b, d, t, n) of the three forwards: a = exp2(dt A log2e), h = a h + dt u B and
// y += C h, with no shuffles (the chunked kernel's lane scan costs about as much again) and no
// cross-lane sum over N (the sequential kernel's). Its parallelism is batch * dim threads, so it
// only pays when there are enough rows to give every SM a few warps (fwd_kernel_for); each thread's
// 16 independent state chains are its latency hiding. B and C, shared by the block's channels, are
// staged in shared memory a tile ahead with cp.async and read as broadcast float4s; u, delta and z
// are loaded one group of kRwItems steps ahead into registers, and asked of L2 further ahead.
#include "models/ops/selective_scan/selective_scan_ex2_poly.h"
#include "models/ops/selective_scan/selective_scan_stage.cuh"

namespace mdqn::ops::cuda::detail {

constexpr int kRwThreads = 64;   // channels per block: at (16, 2048) 512 blocks, ~4 per SM
constexpr int kRwItems = kCkItems;  // steps per register group (two 16-byte loads per row; ck_store)
constexpr int kRwTile = 64;      // steps of B/C per staged shared-memory tile
constexpr int kRwL2Ahead = 128;  // steps ahead at which u, delta and z are asked of L2

// One group's raw inputs of a row: kRwItems steps of u, delta and (if present) z from t0.
struct RwGroup {
  float u[kRwItems], dl[kRwItems], z[kRwItems];
};
__device__ __forceinline__ void rw_load(RwGroup& g, const float* u, const float* dl, const float* z,
                                        const SelectiveScanParams& p, int64_t t0, int vec) {
  load_seq<kRwItems>(u, p.u_l_stride, t0, p.seqlen, vec & kVecU, g.u);
  load_seq<kRwItems>(dl, p.delta_l_stride, t0, p.seqlen, vec & kVecDelta, g.dl);
  if (z) load_seq<kRwItems>(z, p.z_l_stride, t0, p.seqlen, vec & kVecZ, g.z);
}

// grid (ngroups * tiles_per_group, batch), kRwThreads threads; needs dstate <= kN. The first kPoly
// states take their decay from ex2_poly: the SFU does 16 exp2 per SM per clock against 128 FMAs,
// so with every decay on it the kernel waits on the SFU while the FMA pipe idles.
template <int kN, int kPoly>
__global__ void __launch_bounds__(kRwThreads)
    scan_fwd_rows_kernel(const SelectiveScanParams p, int vec, int64_t tiles_per_group) {
  static_assert(kRwTile % kRwItems == 0 && kRwL2Ahead % 32 == 0, "tiles hold whole groups");
  __shared__ __align__(16) float sBC[2][2][kN][kRwTile];  // double-buffered [B or C][n][step]
  const int64_t g = blockIdx.x / tiles_per_group;
  const int64_t c = (blockIdx.x % tiles_per_group) * kRwThreads + threadIdx.x;
  const int64_t b = blockIdx.y, L = p.seqlen;
  // A channel past its group's end runs channel 0 of the group (it must reach the barriers) and
  // stores nothing.
  const bool ok = c < p.dim_per_group;
  const int64_t d = g * p.dim_per_group + (ok ? c : 0);
  float A2[kN], h[kN];
#pragma unroll
  for (int n = 0; n < kN; ++n) {
    A2[n] = n < p.dstate ? fptr(p.A_ptr)[d * p.A_d_stride + n * p.A_n_stride] * kLog2e : 0.f;
    h[n] = 0.f;
  }
  const float Dd = p.D_ptr ? fptr(p.D_ptr)[d * p.D_stride] : 0.f;
  const float bias = p.delta_bias_ptr ? fptr(p.delta_bias_ptr)[d * p.delta_bias_stride] : 0.f;
  const FwdRowPtrs rp = fwd_row_ptrs(p, b, d, g);
  const float *u = rp.u, *dl = rp.dl, *z = rp.z, *Bg = rp.Bg, *Cg = rp.Cg;
  float* out = rp.out;
  const int64_t n_tiles = (L + kRwTile - 1) / kRwTile;

  stage_bc_tile<kRwThreads, kRwTile, kN, false>(sBC[0], p, Bg, Cg, 0, vec);
  cp_async_commit();
  RwGroup next;
  rw_load(next, u, dl, z, p, 0, vec);
  for (int64_t j = 0; j < n_tiles; ++j) {
    if (j + 1 < n_tiles)
      stage_bc_tile<kRwThreads, kRwTile, kN, false>(sBC[(j + 1) & 1], p, Bg, Cg, (j + 1) * kRwTile, vec);
    cp_async_commit();  // possibly empty: keeps "all but the newest group" meaning tile j
    cp_async_wait_prev();
    __syncthreads();
    const float(&tB)[kN][kRwTile] = sBC[j & 1][0];
    const float(&tC)[kN][kRwTile] = sBC[j & 1][1];
#pragma unroll 1
    for (int q = 0; q < kRwTile / kRwItems; ++q) {
      const int64_t t0 = j * kRwTile + q * kRwItems;
      if (t0 >= L) break;  // uniform over the block
      const RwGroup cur = next;
      if (t0 + kRwItems < L) rw_load(next, u, dl, z, p, t0 + kRwItems, vec);
      if (t0 % 32 == 0 && t0 + kRwL2Ahead < L) {  // one 128-byte line of each row per 32 steps
        const int64_t ta = t0 + kRwL2Ahead;
        prefetch_l2(u + ta * p.u_l_stride);
        prefetch_l2(dl + ta * p.delta_l_stride);
        if (z) prefetch_l2(z + ta * p.z_l_stride);
      }
      const int valid = L - t0 < kRwItems ? static_cast<int>(L - t0) : kRwItems;  // 32-bit compares below
      float dt[kRwItems], dtu[kRwItems], y[kRwItems];
#pragma unroll
      for (int i = 0; i < kRwItems; ++i) {
        float x = cur.dl[i] + bias;
        if (p.delta_softplus) x = softplus_fast(x);
        dt[i] = i < valid ? x : 0.f;  // past L: decay exp2(0) = 1 and input 0, the identity
        dtu[i] = dt[i] * cur.u[i];
        y[i] = Dd * cur.u[i];
      }
      const int off = q * kRwItems;
#pragma unroll
      for (int n = 0; n < kN; ++n) {
#pragma unroll
        for (int v = 0; v < kRwItems / 4; ++v) {
          const float4 bq = *reinterpret_cast<const float4*>(&tB[n][off + 4 * v]);
          const float4 cq = *reinterpret_cast<const float4*>(&tC[n][off + 4 * v]);
          const float Bv[4] = {bq.x, bq.y, bq.z, bq.w}, Cv[4] = {cq.x, cq.y, cq.z, cq.w};
#pragma unroll
          for (int e = 0; e < 4; ++e) {
            const int i = 4 * v + e;
            const float a = n < kPoly ? ops::detail::ex2_poly(dt[i] * A2[n]) : ex2_approx(dt[i] * A2[n]);
            h[n] = fmaf(a, h[n], dtu[i] * Bv[e]);
            y[i] = fmaf(Cv[e], h[n], y[i]);
          }
        }
      }
      if (z) {
#pragma unroll
        for (int i = 0; i < kRwItems; ++i) y[i] *= silu_fast(cur.z[i]);
      }
      if (ok) ck_store(out, p.out_l_stride, t0, L, vec & kVecOut, y);
    }
    __syncthreads();  // tile j's buffer is restaged at iteration j + 1
  }
}

}  // namespace mdqn::ops::cuda::detail
