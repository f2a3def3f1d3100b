#pragma once
// The state loop's body of the chunked forward (selective_scan_chunked.cuh): for one state of one
// channel, a lane composes the affine maps of its steps, h -> a h + b with a = exp2(dt A log2e) and
// b = dt u B, a shuffle scan over the channel's lanes gives the state entering each lane (lane 0
// folds in the state carried from the previous chunk), and y += C h is accumulated in registers.
#include "models/ops/selective_scan/selective_scan_chunked_cfg.cuh"

namespace mdqn::ops::cuda::detail {

// a2: A * log2e of the state; H: its state at the end of the previous chunk, which the channel's last
// lane overwrites with the state at the end of this one. Two passes over the lane's steps: first its
// total map h_out = pt h_in + qt (the decays' product as one exp2 of the summed dt sdt, the offset by
// Horner's rule), then, from the state entering the lane, h = a h + b and y += C h step by step: one
// multiply per step fewer than keeping every prefix map (P_i, Q_i) and forming P_i h_in + Q_i.
__device__ __forceinline__ void ck_state_maps(const float (&dt)[CkCfg::kItems], const float (&dtu)[CkCfg::kItems],
                                              float sdt, const float (&Bv)[CkCfg::kItems],
                                              const float (&Cv)[CkCfg::kItems], float a2, float* H, int tl,
                                              float (&y)[CkCfg::kItems]) {
  constexpr int K = CkCfg::kItems, TL = CkCfg::kTL;
  float P[K], Q[K], qt = 0.f;
#pragma unroll
  for (int i = 0; i < K; ++i) {
    P[i] = ex2_approx(dt[i] * a2), Q[i] = dtu[i] * Bv[i];
    qt = i ? fmaf(P[i], qt, Q[i]) : Q[i];
  }
  float pt = ex2_approx(sdt * a2);
  // Lane 0 folds the carried state in, so the scan's q is the state at each lane's end.
  const float carry = tl == 0 ? *H : 0.f;
  if (tl == 0) qt = fmaf(pt, carry, qt);
#pragma unroll
  for (int o = 1; o < TL; o *= 2) {
    const float pp = __shfl_up_sync(0xffffffffu, pt, o, TL);
    const float qp = __shfl_up_sync(0xffffffffu, qt, o, TL);
    if (tl >= o) qt = fmaf(pt, qp, qt), pt *= pp;
  }
  float hin = __shfl_up_sync(0xffffffffu, qt, 1, TL);
  if (tl == 0) hin = carry;
#pragma unroll
  for (int i = 0; i < K; ++i) {
    hin = fmaf(P[i], hin, Q[i]);
    y[i] = fmaf(Cv[i], hin, y[i]);
  }
  if (tl == TL - 1) *H = qt;  // read next chunk by lane 0 (after the caller's __syncwarp)
}

// B and C of state n at this lane's steps, from the staged tile (16-byte reads).
template <int K, class Tile>
__device__ __forceinline__ void ck_read_bc(const Tile& tileBC, int n, int off, float (&Bv)[K], float (&Cv)[K]) {
#pragma unroll
  for (int q = 0; q < K / 4; ++q) {
    const float4 bq = *reinterpret_cast<const float4*>(&tileBC[0][n][off + 4 * q]);
    const float4 cq = *reinterpret_cast<const float4*>(&tileBC[1][n][off + 4 * q]);
    Bv[4 * q] = bq.x, Bv[4 * q + 1] = bq.y, Bv[4 * q + 2] = bq.z, Bv[4 * q + 3] = bq.w;
    Cv[4 * q] = cq.x, Cv[4 * q + 1] = cq.y, Cv[4 * q + 2] = cq.z, Cv[4 * q + 3] = cq.w;
  }
}

}  // namespace mdqn::ops::cuda::detail
