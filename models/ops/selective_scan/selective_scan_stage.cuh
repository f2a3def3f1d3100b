#pragma once
// Staging of B and C tiles in shared memory for the chunked long-sequence forward: every channel of a
// block reads B_t and C_t from shared memory, so a block loads each (n, t) of its B/C group once, a
// tile ahead, with cp.async.
#include "models/ops/selective_scan/selective_scan_chunked_util.cuh"
#include "models/ops/selective_scan/selective_scan_kernel.cuh"

namespace mdqn::ops::cuda::detail {

// Stages B and C of states n < p.dstate over steps [t0, t0 + kTile) into buf[B or C][n][step], the
// step index padded by ck_pad: 16-byte cp.async where the row allows it, else guarded scalar loads,
// zero past L (those steps are masked to the identity anyway).
template <int kThreads, int kTile, class Buf>
__device__ __forceinline__ void stage_bc_tile(Buf& buf, const SelectiveScanParams& p, const float* Bg, const float* Cg,
                                              int64_t t0, int vec) {
  constexpr int kQ = kTile / 4;
  const int per = p.dstate * kQ;
  for (int idx = threadIdx.x; idx < 2 * per; idx += kThreads) {
    const int which = idx >= per, rem = idx - which * per, n = rem / kQ, q = rem % kQ;
    const float* src = which ? Cg + n * p.C_n_stride : Bg + n * p.B_n_stride;
    const int64_t ls = which ? p.C_l_stride : p.B_l_stride, t = t0 + 4 * q;
    float* dst = &buf[which][n][ck_pad(4 * q)];
    if ((vec & (which ? kVecC : kVecB)) && t + 4 <= p.seqlen) {
      cp_async16(dst, src + t);
    } else {
#pragma unroll
      for (int e = 0; e < 4; ++e) dst[e] = t + e < p.seqlen ? src[(t + e) * ls] : 0.f;
    }
  }
}

}  // namespace mdqn::ops::cuda::detail
