#pragma once
// The selective-scan backward's last launch (selective_scan_bwd_launch.cuh): the fixed-order sums of
// the gradient pass's per-block and per-row partials (selective_scan_bwd_kernel.cuh) into dB, dC,
// dA, dD and ddelta_bias. No atomics: repeated calls give equal bits.
#include "models/ops/selective_scan/selective_scan_device.cuh"

namespace mdqn::ops::cuda::detail {

// The backward's fixed-order reductions, one launch (at RL sizes each launch is a few microseconds
// of host time): elements [0, 2 * outer * inner) sum dB / dC over a group's `tiles` blocks (when
// tiles > 1, else none), the next dim * dstate + 2 * dim elements sum dA[d, n], dD[d] and
// ddelta_bias[d] over the batch. Each output is one thread's in-order sum: deterministic.
__global__ void reduce_partials_kernel(const SelectiveScanBwdParams p, ScanBwdWorkspace ws, int64_t outer,
                                       int64_t tiles, int64_t inner) {
  const int64_t n_bc = tiles > 1 ? outer * inner : 0, nA = p.dim * p.dstate;
  const int64_t total = 2 * n_bc + nA + 2 * p.dim;
  for (int64_t i = blockIdx.x * static_cast<int64_t>(blockDim.x) + threadIdx.x; i < total;
       i += static_cast<int64_t>(gridDim.x) * blockDim.x) {
    if (i < 2 * n_bc) {
      const bool is_c = i >= n_bc;
      const int64_t o = (is_c ? i - n_bc : i) / inner, e = (is_c ? i - n_bc : i) % inner;
      const float* part = is_c ? ws.dC_part : ws.dB_part;
      float s = 0.f;
      for (int64_t t = 0; t < tiles; ++t) s += part[(o * tiles + t) * inner + e];
      static_cast<float*>(is_c ? p.dC_ptr : p.dB_ptr)[o * inner + e] = s;
      continue;
    }
    const int64_t r = i - 2 * n_bc;
    const float* src = ws.dA_part;
    float* dst = static_cast<float*>(p.dA_ptr);
    int64_t e = r, stride = nA;
    if (r >= nA + p.dim) {
      src = ws.ddelta_bias_part, dst = static_cast<float*>(p.ddelta_bias_ptr), e = r - nA - p.dim, stride = p.dim;
    } else if (r >= nA) {
      src = ws.dD_part, dst = static_cast<float*>(p.dD_ptr), e = r - nA, stride = p.dim;
    }
    if (!dst) continue;
    float s = 0.f;
    for (int64_t b = 0; b < p.batch; ++b) s += src[b * stride + e];
    dst[e] = s;
  }
}

}  // namespace mdqn::ops::cuda::detail
