#pragma once
// Long-sequence forward of the float32 selective scan: time-parallel. A block is Cfg::kRows channels
// of one (batch, B/C group); a channel is Cfg::kTL lanes of a warp, each lane owning Cfg::kItems
// consecutive steps of a Cfg::kChunk-step chunk. Per state n, each lane composes its steps' affine
// maps (a, b) = (exp2(dt A log2e), dt u B), a kTL-lane shuffle scan turns the lane totals into the
// state entering each lane (seeded with the state carried from the previous chunk), and y += C h is
// accumulated over n in registers. B and C, shared by all the block's channels, are staged in shared
// memory one kCkTile-step tile ahead with cp.async (so L2 serves them once per block, not once per
// channel). Only the state at each chunk's end leaves the scan (shared memory). The state loop's
// body is selective_scan_chunked_state.cuh; the layout, selective_scan_chunked_cfg.cuh.
#include "models/ops/selective_scan/selective_scan_chunked_cfg.cuh"
#include "models/ops/selective_scan/selective_scan_chunked_state.cuh"
#include "models/ops/selective_scan/selective_scan_stage.cuh"

namespace mdqn::ops::cuda::detail {

using CkTileBuf = float[2][kCkNMax][kCkRowPad];  // [B or C][n][padded step]

// grid (ngroups * tiles_per_group, batch); needs dstate <= kCkNMax. Cfg is CkCfg (a template so that
// the emulated tests' translation unit and the .cu file may both define it).
template <class Cfg>
__global__ void __launch_bounds__(Cfg::kThreads, Cfg::kMinBlocks)
    scan_fwd_chunked_kernel(const SelectiveScanParams p, int vec, int64_t tiles_per_group) {
  constexpr int kCkTL = Cfg::kTL, kCkThreads = Cfg::kThreads, kItems = Cfg::kItems;
  constexpr int kCkChunk = Cfg::kChunk, kCkRows = Cfg::kRows;
  __shared__ __align__(16) float sBC[2][2][kCkNMax][kCkRowPad];  // double-buffered B/C tiles
  __shared__ float sA2[kCkRows][kCkNMax + 1];  // A * log2e; +1 column: channel rows on distinct banks
  __shared__ float sH[kCkRows][kCkNMax + 1];   // state at the end of the previous chunk
  const int tl = threadIdx.x % kCkTL;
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
  const int row = threadIdx.x / kCkTL;  // this thread's channel within the block
  const bool ok = c0 + row < p.dim_per_group;
  const int64_t d = g * p.dim_per_group + (ok ? c0 + row : c0);
  const float Dd = p.D_ptr ? fptr(p.D_ptr)[d * p.D_stride] : 0.f;
  const float bias = p.delta_bias_ptr ? fptr(p.delta_bias_ptr)[d * p.delta_bias_stride] : 0.f;
  const FwdRowPtrs rp = fwd_row_ptrs(p, b, d, g);
  const float *u = rp.u, *dl = rp.dl, *z = rp.z, *Bg = rp.Bg, *Cg = rp.Cg;
  float* out = rp.out;
  const int64_t n_tiles = (L + kCkTile - 1) / kCkTile;
  // u and delta of this lane's steps, loaded one chunk ahead.
  float uu[kItems], dd[kItems];
  const auto load_ud = [&](int64_t t0) {
    load_seq<kItems>(u, p.u_l_stride, t0, L, vec & kVecU, uu);
    load_seq<kItems>(dl, p.delta_l_stride, t0, L, vec & kVecDelta, dd);
  };
  load_ud(tl * kItems);

  stage_bc_tile<kCkThreads, kCkTile>(sBC[0], p, Bg, Cg, 0, vec);
  cp_async_commit();
  for (int64_t j = 0; j < n_tiles; ++j) {
    if (j + 1 < n_tiles) stage_bc_tile<kCkThreads, kCkTile>(sBC[(j + 1) & 1], p, Bg, Cg, (j + 1) * kCkTile, vec);
    cp_async_commit();  // possibly empty: keeps "all but the newest group" meaning tile j
    cp_async_wait_prev();
    __syncthreads();
    const CkTileBuf& tileBC = sBC[j & 1];
#pragma unroll 1
    for (int c = 0; c < kCkTile / kCkChunk; ++c) {
      const int64_t tc = j * kCkTile + c * kCkChunk;
      if (tc >= L) break;  // uniform over the block
      const int64_t ts = tc + tl * kItems;  // this lane's first step
      // The next chunks' rows are fetched into L2 now, so their loads below hit L2, not DRAM.
      if (ts + 2 * kCkChunk < L) {
        prefetch_l2(u + (ts + 2 * kCkChunk) * p.u_l_stride);
        prefetch_l2(dl + (ts + 2 * kCkChunk) * p.delta_l_stride);
        if (z) prefetch_l2(z + (ts + 2 * kCkChunk) * p.z_l_stride);
      }
      float dt[kItems], dtu[kItems], y[kItems], sdt = 0.f;
      // Steps of this lane before L (32-bit compares below instead of 64-bit ones per step).
      const int valid = ts >= L ? 0 : L - ts < kItems ? static_cast<int>(L - ts) : kItems;
      float x[kItems];
#pragma unroll
      for (int i = 0; i < kItems; ++i) x[i] = dd[i] + bias;
      if (p.delta_softplus) {  // one branch per chunk, not one per step
#pragma unroll
        for (int i = 0; i < kItems; ++i) x[i] = softplus_fast(x[i]);
      }
#pragma unroll
      for (int i = 0; i < kItems; ++i) {
        dt[i] = i < valid ? x[i] : 0.f;  // past L: decay exp2(0) = 1 and input 0, the identity
        dtu[i] = dt[i] * uu[i];
        y[i] = Dd * uu[i];
        sdt = i ? sdt + dt[i] : dt[i];
      }
      const int off = ck_pad(c * kCkChunk + tl * kItems);
#pragma unroll 1
      for (int n = 0; n < N; ++n) {
        float Bv[kItems], Cv[kItems];
        ck_read_bc(tileBC, n, off, Bv, Cv);
        ck_state_maps(dt, dtu, sdt, Bv, Cv, sA2[row][n], &sH[row][n], tl, y);
      }
      load_ud(ts + kCkChunk);  // past L: zeros, unused
      if (z) {
        float zz[kItems];
        load_seq<kItems>(z, p.z_l_stride, ts, L, vec & kVecZ, zz);
#pragma unroll
        for (int i = 0; i < kItems; ++i) y[i] *= silu_fast(zz[i]);
      }
      if (ok) ck_store(out, p.out_l_stride, ts, L, vec & kVecOut, y);
      __syncwarp();
    }
    __syncthreads();  // tile j's buffer is restaged at iteration j + 1
  }
}

}  // namespace mdqn::ops::cuda::detail
