#pragma once
// The backward's launch sequence, written once: checkpoint pass (when the sequence spans more than
// one register chunk), gradient pass, then the fixed-order reductions over a group's blocks and over
// the batch. A Launch policy carries it out (selective_scan_launch.cuh): StreamLaunch on a CUDA
// stream (launch_bwd_f32), the emulated tests' policy on host threads.
#include <algorithm>
#include <stdexcept>

#include "models/ops/selective_scan/selective_scan_bwd_kernel.cuh"
#include "models/ops/selective_scan/selective_scan_reduce_kernel.cuh"
#include "models/ops/selective_scan/selective_scan_launch.cuh"

namespace mdqn::ops::cuda::detail {

template <class Launch>
void run_bwd_f32(const SelectiveScanBwdParams& p, const ScanBwdWorkspace& ws, Launch&& launch) {
  const ScanGeometry g = scan_geometry(p);
  if (p.batch * p.dim == 0 || p.seqlen == 0) return;
  if (p.batch > 65535) throw std::runtime_error("selective_scan CUDA backward: batch must be <= 65535");
  int vec = vec_mask(p);
  if (row_vec_ok(p.dout_ptr, p.dout_l_stride, p.dout_batch_stride, p.dout_d_stride)) vec |= kVecDout;
  geometry_switch(g, [&](auto w, auto s) {
    constexpr int W = decltype(w)::value, S = decltype(s)::value;
    if (g.n_chunks > 1)
      launch("scan_fwd_kernel (checkpoints)", scan_fwd_kernel<W, S, chunk_for(S), true>, dim3(fwd_blocks(p, g)),
             kScanThreads, p, vec, ws.states, g.n_chunks);
    launch("scan_bwd_kernel", scan_bwd_kernel<W, S>,
           dim3(static_cast<unsigned>(p.ngroups * g.tiles_per_group), static_cast<unsigned>(p.batch)), kScanThreads, p,
           vec, g.n_chunks, g.tiles_per_group, ws);
  });
  const int64_t outer = p.batch * p.ngroups, inner = p.dstate * p.seqlen;
  const int64_t total = (g.tiles_per_group > 1 ? 2 * outer * inner : 0) + p.dim * p.dstate + 2 * p.dim;
  launch("reduce_partials_kernel", reduce_partials_kernel,
         dim3(static_cast<unsigned>(std::min<int64_t>((total + 255) / 256, 4096))), 256, p, ws, outer,
         g.tiles_per_group, inner);
}

}  // namespace mdqn::ops::cuda::detail
