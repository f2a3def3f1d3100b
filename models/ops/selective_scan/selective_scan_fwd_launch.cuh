#pragma once
// The forward's launch sequence, written once: which kernel runs, over which grid, with which
// 16-byte-vector mask. A Launch policy carries it out (selective_scan_launch.cuh): StreamLaunch
// launches on a CUDA stream (launch_fwd_f32), the emulated tests' policy runs the same kernels' source
// on host threads, so those tests check these choices too and not a copy of them.
#include "models/ops/selective_scan/selective_scan_chunked.cuh"
#include "models/ops/selective_scan/selective_scan_kernel.cuh"
#include "models/ops/selective_scan/selective_scan_launch.cuh"

namespace mdqn::ops::cuda::detail {

// The chunked kernel; blocks of one (batch, group) never span two groups.
template <class Launch>
void run_chunked_fwd(const SelectiveScanParams& p, int vec, Launch& launch) {
  const int64_t tiles = (p.dim_per_group + CkCfg::kRows - 1) / CkCfg::kRows;
  launch("scan_fwd_chunked_kernel", &scan_fwd_chunked_kernel<CkCfg>,
         dim3(static_cast<unsigned>(p.ngroups * tiles), static_cast<unsigned>(p.batch)), CkCfg::kThreads, p, vec, tiles);
}

template <class Launch>
void run_fwd_f32(const SelectiveScanParams& p, FwdKernel kernel, Launch&& launch) {
  if (p.batch * p.dim == 0 || p.seqlen == 0) return;
  int vec = vec_mask(p);
  if (kernel == FwdKernel::kChunked) {
    // The chunked kernel stores 16-byte vectors of out where its rows allow.
    if (row_vec_ok(p.out_ptr, p.out_l_stride, p.out_batch_stride, p.out_d_stride)) vec |= kVecOut;
    run_chunked_fwd(p, vec, launch);
    return;
  }
  const ScanGeometry g = scan_geometry(p);
  geometry_switch(g, [&](auto w, auto s) {
    constexpr int W = decltype(w)::value, S = decltype(s)::value, KT = fwd_chunk_for(S);
    launch("scan_fwd_kernel", scan_fwd_kernel<W, S, KT, false>, dim3(fwd_blocks(p, g)), kScanThreads, p, vec,
           nullptr, (p.seqlen + KT - 1) / KT);
  });
}

}  // namespace mdqn::ops::cuda::detail
