#pragma once
// The state loop's body of the chunked forward (selective_scan_chunked.cuh): for NS consecutive
// states of one channel, a lane composes the affine maps of its steps, h -> a h + b with
// a = exp2(dt A log2e) and b = dt u B, a shuffle scan over the channel's lanes gives the state
// entering each lane (lane 0 folds in the state carried from the previous chunk), and y += C h is
// accumulated in registers. Two states at once (NS = 2) give the scheduler two independent
// dependency chains per warp: at 2 blocks per SM (16 warps) the single chain left issue slots idle.
#include "models/ops/selective_scan/selective_scan_chunked_util.cuh"

namespace mdqn::ops::cuda::detail {

// A2: A * log2e of states n .. n + NS - 1; H: their state at the end of the previous chunk, which
// the channel's last lane overwrites with the state at the end of this one.
template <class Cfg, int NS>
__device__ __forceinline__ void ck_state_maps(const float (&dt)[Cfg::kItems], const float (&dtu)[Cfg::kItems],
                                              float sdt, const float (&Bv)[NS][Cfg::kItems],
                                              const float (&Cv)[NS][Cfg::kItems], const float* A2, float* H, int tl,
                                              float (&y)[Cfg::kItems]) {
  constexpr int K = Cfg::kItems, TL = Cfg::kTL;
  // This lane's total map h_out = pt h_in + qt; P, Q: each step's own map (two-pass) or every prefix
  // map, h_i = P_i h_in + Q_i (one pass).
  float P[NS][K], Q[NS][K], pt[NS], qt[NS], carry[NS], hin[NS];
#pragma unroll
  for (int s = 0; s < NS; ++s) {
    const float a2 = A2[s];
    if constexpr (Cfg::kTwoPass) {
      // The decays' product as one exp2 of the summed dt; the offset by Horner's rule.
#pragma unroll
      for (int i = 0; i < K; ++i) {
        P[s][i] = ex2_approx(dt[i] * a2), Q[s][i] = dtu[i] * Bv[s][i];
        qt[s] = i ? fmaf(P[s][i], qt[s], Q[s][i]) : Q[s][i];
      }
      pt[s] = ex2_approx(sdt * a2);
    } else {
#pragma unroll
      for (int i = 0; i < K; ++i) {
        const float a = ex2_approx(dt[i] * a2), bb = dtu[i] * Bv[s][i];
        P[s][i] = i ? P[s][i - 1] * a : a;
        Q[s][i] = i ? fmaf(a, Q[s][i - 1], bb) : bb;
      }
      pt[s] = P[s][K - 1], qt[s] = Q[s][K - 1];
    }
    // Lane 0 folds the carried state in, so the scan's q is the state at each lane's end.
    carry[s] = tl == 0 ? H[s] : 0.f;
    if (tl == 0) qt[s] = fmaf(pt[s], carry[s], qt[s]);
  }
#pragma unroll
  for (int o = 1; o < TL; o *= 2) {
#pragma unroll
    for (int s = 0; s < NS; ++s) {
      const float pp = __shfl_up_sync(0xffffffffu, pt[s], o, TL);
      const float qp = __shfl_up_sync(0xffffffffu, qt[s], o, TL);
      if (tl >= o) qt[s] = fmaf(pt[s], qp, qt[s]), pt[s] *= pp;
    }
  }
#pragma unroll
  for (int s = 0; s < NS; ++s) {
    hin[s] = __shfl_up_sync(0xffffffffu, qt[s], 1, TL);
    if (tl == 0) hin[s] = carry[s];
  }
  // y over the states in order n, n + 1 at every step: the same sums as one state at a time.
#pragma unroll
  for (int i = 0; i < K; ++i) {
#pragma unroll
    for (int s = 0; s < NS; ++s) {
      if constexpr (Cfg::kTwoPass) {
        hin[s] = fmaf(P[s][i], hin[s], Q[s][i]);
        y[i] = fmaf(Cv[s][i], hin[s], y[i]);
      } else {
        y[i] = fmaf(Cv[s][i], fmaf(P[s][i], hin[s], Q[s][i]), y[i]);
      }
    }
  }
  if (tl == TL - 1) {  // read next chunk by lane 0 (after the caller's __syncwarp)
#pragma unroll
    for (int s = 0; s < NS; ++s) H[s] = qt[s];
  }
}

// B and C of states n .. n + NS - 1 at this lane's steps, from the staged tile (16-byte reads).
template <int K, int NS, class Tile>
__device__ __forceinline__ void ck_read_bc(const Tile& tileBC, int n, int off, float (&Bv)[NS][K], float (&Cv)[NS][K]) {
#pragma unroll
  for (int s = 0; s < NS; ++s)
#pragma unroll
    for (int q = 0; q < K / 4; ++q) {
      const float4 bq = *reinterpret_cast<const float4*>(&tileBC[0][n + s][off + 4 * q]);
      const float4 cq = *reinterpret_cast<const float4*>(&tileBC[1][n + s][off + 4 * q]);
      Bv[s][4 * q] = bq.x, Bv[s][4 * q + 1] = bq.y, Bv[s][4 * q + 2] = bq.z, Bv[s][4 * q + 3] = bq.w;
      Cv[s][4 * q] = cq.x, Cv[s][4 * q + 1] = cq.y, Cv[s][4 * q + 2] = cq.z, Cv[s][4 * q + 3] = cq.w;
    }
}

}  // namespace mdqn::ops::cuda::detail
