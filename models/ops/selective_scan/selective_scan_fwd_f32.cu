// Forward launcher of the float32 selective scan: one kernel, one thread group per (batch, channel).
#include "models/ops/selective_scan/selective_scan_launch.cuh"

namespace mdqn::ops::cuda {

void launch_fwd_f32(const SelectiveScanParams& p, CUstream_st* stream) {
  const ScanGeometry g = scan_geometry(p);
  if (p.batch * p.dim == 0 || p.seqlen == 0) return;
  const int vec = detail::vec_mask(p);
  detail::geometry_switch(g, [&](auto w, auto s) {
    constexpr int W = decltype(w)::value, S = decltype(s)::value;
    constexpr int KT = detail::fwd_chunk_for(S);
    detail::scan_fwd_kernel<W, S, KT, false>
        <<<detail::fwd_blocks(p, g), kScanThreads, 0, stream>>>(p, vec, nullptr, (p.seqlen + KT - 1) / KT);
  });
  detail::check_launch("scan_fwd_kernel");
}

}  // namespace mdqn::ops::cuda
