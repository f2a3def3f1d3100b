#pragma once
// Long-sequence forward of the float32 selective scan (spec §5.1-5.3, issue 8): time-parallel.
// A block is Cfg::kRows channels of one (batch, B/C group); a channel is Cfg::kTL lanes of a warp,
// each lane owning Cfg::kItems consecutive steps of a kChunk-step chunk; a thread holds kChan channels
// so that one shared-memory read of B_t, C_t serves them all. Per state n, each lane composes its steps'
// affine maps (a, b) = (exp2(dt A log2e), dt u B), a kCkTL-lane shuffle scan turns the lane totals
// into the state entering each lane (seeded with the state carried from the previous chunk), and
// y += C h is accumulated over n in registers. B and C, shared by all the block's channels, are
// staged in shared memory one kCkTile-step tile ahead with cp.async (so L2 serves them once per
// block, not once per channel). Only the state at each chunk's end leaves the scan (shared memory).
// The state loop's body is selective_scan_chunked_state.cuh (one or two passes over a lane's steps);
// the mappings, and which of the loading schemes each uses, are selective_scan_chunked_cfg.cuh.
#include "models/ops/selective_scan/selective_scan_chunked_cfg.cuh"
#include "models/ops/selective_scan/selective_scan_chunked_state.cuh"
#include "models/ops/selective_scan/selective_scan_stage.cuh"

namespace mdqn::ops::cuda::detail {

using CkTileBuf = float[2][kCkNMax][kCkRowPad];  // [B or C][n][padded step]

// grid (ngroups * tiles_per_group, batch); needs dstate <= kCkNMax.
template <class Cfg>
__global__ void __launch_bounds__(Cfg::kThreads, Cfg::kMinBlocks)
    scan_fwd_chunked_kernel(const SelectiveScanParams p, int vec, int64_t tiles_per_group) {
  constexpr int kCkTL = Cfg::kTL, kCkChan = Cfg::kChan, kCkThreads = Cfg::kThreads, kItems = Cfg::kItems;
  constexpr int kCkChunk = Cfg::kChunk, kCkRows = Cfg::kRows;
  __shared__ __align__(16) float sBC[2][2][kCkNMax][kCkRowPad];  // double-buffered B/C tiles
  __shared__ float sA2[kCkRows][kCkNMax + 1];  // A * log2e; +1 column: channel rows on distinct banks
  __shared__ float sH[kCkRows][kCkNMax + 1];   // state at the end of the previous chunk
  const int lane = threadIdx.x % 32, cg = lane / kCkTL, tl = lane % kCkTL;
  const int64_t g = blockIdx.x / tiles_per_group, c0 = (blockIdx.x % tiles_per_group) * kCkRows;
  const int64_t b = blockIdx.y, L = p.seqlen;
  const int N = p.dstate;
  // Channels past the group's end compute a copy of channel c0 (so every lane reaches the shuffles)
  // and store nothing.
  for (int i = threadIdx.x; i < kCkRows * N; i += kCkThreads) {
    const int r = i / N, n = i % N;
    const int64_t d = g * p.dim_per_group + (c0 + r < p.dim_per_group ? c0 + r : c0);
    sA2[r][n] = fptr(p.A_ptr)[d * p.A_d_stride + n * p.A_n_stride] * kLog2e;
    sH[r][n] = 0.f;
  }
  int row[kCkChan];
  bool ok[kCkChan];
  int64_t d[kCkChan];
  float Dd[kCkChan], bias[kCkChan];
#pragma unroll
  for (int k = 0; k < kCkChan; ++k) {
    row[k] = (threadIdx.x / 32) * (32 / kCkTL) * kCkChan + cg * kCkChan + k;
    ok[k] = c0 + row[k] < p.dim_per_group;
    d[k] = g * p.dim_per_group + (ok[k] ? c0 + row[k] : c0);
    Dd[k] = p.D_ptr ? fptr(p.D_ptr)[d[k] * p.D_stride] : 0.f;
    bias[k] = p.delta_bias_ptr ? fptr(p.delta_bias_ptr)[d[k] * p.delta_bias_stride] : 0.f;
  }
  // Rows of channel 0 of the batch (each channel k adds d[k] times its d stride below) and the B/C of group g.
  const FwdRowPtrs rp = fwd_row_ptrs(p, b, 0, g);
  const float *u = rp.u, *dl = rp.dl, *z = rp.z, *Bg = rp.Bg, *Cg = rp.Cg;
  float* out = rp.out;
  const int64_t n_tiles = (L + kCkTile - 1) / kCkTile;
  // u and delta of this lane's steps from t0 (Cfg::kPrefetch: one chunk ahead).
  float uu[kCkChan][kItems], dd[kCkChan][kItems];
  const auto load_ud = [&](int64_t t0) {
#pragma unroll
    for (int k = 0; k < kCkChan; ++k) {
      load_seq<kItems>(u + d[k] * p.u_d_stride, p.u_l_stride, t0, L, vec & kVecU, uu[k]);
      load_seq<kItems>(dl + d[k] * p.delta_d_stride, p.delta_l_stride, t0, L, vec & kVecDelta, dd[k]);
    }
  };
  if constexpr (Cfg::kPrefetch) load_ud(tl * kItems);

  stage_bc_tile<kCkThreads, kCkTile, 0, true>(sBC[0], p, Bg, Cg, 0, vec);
  cp_async_commit();
  for (int64_t j = 0; j < n_tiles; ++j) {
    if (j + 1 < n_tiles)
      stage_bc_tile<kCkThreads, kCkTile, 0, true>(sBC[(j + 1) & 1], p, Bg, Cg, (j + 1) * kCkTile, vec);
    cp_async_commit();  // possibly empty: keeps "all but the newest group" meaning tile j
    cp_async_wait_prev();
    __syncthreads();
    const CkTileBuf& tileBC = sBC[j & 1];
#pragma unroll 1
    for (int c = 0; c < kCkTile / kCkChunk; ++c) {
      const int64_t tc = j * kCkTile + c * kCkChunk;
      if (tc >= L) break;  // uniform over the block
      const int64_t ts = tc + tl * kItems;  // this lane's first step
      if constexpr (Cfg::kZL1) {  // this chunk's z, read after the state loop
        if (z && ts < L) {
#pragma unroll
          for (int k = 0; k < kCkChan; ++k) prefetch_l1(z + d[k] * p.z_d_stride + ts * p.z_l_stride);
        }
      }
      // The next chunks' rows are fetched into L2 now, so their loads below hit L2, not DRAM.
      if (ts + 2 * kCkChunk < L) {
#pragma unroll
        for (int k = 0; k < kCkChan; ++k) {
          prefetch_l2(u + d[k] * p.u_d_stride + (ts + 2 * kCkChunk) * p.u_l_stride);
          prefetch_l2(dl + d[k] * p.delta_d_stride + (ts + 2 * kCkChunk) * p.delta_l_stride);
          if (z) prefetch_l2(z + d[k] * p.z_d_stride + (ts + 2 * kCkChunk) * p.z_l_stride);
        }
      }
      float dt[kCkChan][kItems], dtu[kCkChan][kItems], y[kCkChan][kItems], sdt[kCkChan];
      float zz[kCkChan][kItems];
      // Steps of this lane before L (32-bit compares below instead of 64-bit ones per step).
      const int valid = ts >= L ? 0 : L - ts < kItems ? static_cast<int>(L - ts) : kItems;
      if constexpr (!Cfg::kPrefetch) load_ud(ts);
#pragma unroll
      for (int k = 0; k < kCkChan; ++k) {
        if (Cfg::kZEarly && z) load_seq<kItems>(z + d[k] * p.z_d_stride, p.z_l_stride, ts, L, vec & kVecZ, zz[k]);
        float x[kItems];
#pragma unroll
        for (int i = 0; i < kItems; ++i) x[i] = dd[k][i] + bias[k];
        if (p.delta_softplus) {  // one branch per chunk, not one per step
#pragma unroll
          for (int i = 0; i < kItems; ++i) x[i] = softplus_fast(x[i]);
        }
#pragma unroll
        for (int i = 0; i < kItems; ++i) {
          dt[k][i] = i < valid ? x[i] : 0.f;  // past L: decay exp2(0) = 1 and input 0, the identity
          dtu[k][i] = dt[k][i] * uu[k][i];
          y[k][i] = Dd[k] * uu[k][i];
          sdt[k] = i ? sdt[k] + dt[k][i] : dt[k][i];
        }
      }
      const int off = ck_pad(c * kCkChunk + tl * kItems);
      constexpr int NS = Cfg::kStates;
      int n = 0;
#pragma unroll 1
      for (; n + NS <= N; n += NS) {
        float Bv[NS][kItems], Cv[NS][kItems];
        ck_read_bc(tileBC, n, off, Bv, Cv);
#pragma unroll
        for (int k = 0; k < kCkChan; ++k)
          ck_state_maps<Cfg, NS>(dt[k], dtu[k], sdt[k], Bv, Cv, &sA2[row[k]][n], &sH[row[k]][n], tl, y[k]);
      }
      if constexpr (NS > 1) {  // an odd last state: N is odd
        if (n < N) {
          float Bv[1][kItems], Cv[1][kItems];
          ck_read_bc(tileBC, n, off, Bv, Cv);
#pragma unroll
          for (int k = 0; k < kCkChan; ++k)
            ck_state_maps<Cfg, 1>(dt[k], dtu[k], sdt[k], Bv, Cv, &sA2[row[k]][n], &sH[row[k]][n], tl, y[k]);
        }
      }
      if constexpr (Cfg::kPrefetch) load_ud(ts + kCkChunk);  // past L: zeros, unused
#pragma unroll
      for (int k = 0; k < kCkChan; ++k) {
        if (z) {
          if (!Cfg::kZEarly) load_seq<kItems>(z + d[k] * p.z_d_stride, p.z_l_stride, ts, L, vec & kVecZ, zz[k]);
#pragma unroll
          for (int i = 0; i < kItems; ++i) y[k][i] *= silu_fast(zz[k][i]);
        }
        if (ok[k]) ck_store(out + d[k] * p.out_d_stride, p.out_l_stride, ts, L, vec & kVecOut, y[k]);
      }
      __syncwarp();
    }
    __syncthreads();  // tile j's buffer is restaged at iteration j + 1
  }
}

}  // namespace mdqn::ops::cuda::detail
