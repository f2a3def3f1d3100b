// Backward launcher of the float32 selective scan: checkpoint pass (when the sequence spans more
// than one register chunk), gradient pass, then the fixed-order reductions over blocks and batch.
#include <algorithm>

#include "models/ops/selective_scan/selective_scan_bwd_kernel.cuh"
#include "models/ops/selective_scan/selective_scan_launch.cuh"

namespace mdqn::ops::cuda {

void launch_bwd_f32(const SelectiveScanBwdParams& p, const ScanBwdWorkspace& ws, CUstream_st* stream) {
  const ScanGeometry g = scan_geometry(p);
  if (p.batch * p.dim == 0 || p.seqlen == 0) return;
  if (p.batch > 65535) throw std::runtime_error("selective_scan CUDA backward: batch must be <= 65535");
  int vec = detail::vec_mask(p);
  if (detail::row_vec_ok(p.dout_ptr, p.dout_l_stride, p.dout_batch_stride, p.dout_d_stride)) vec |= detail::kVecDout;
  detail::geometry_switch(g, [&](auto w, auto s) {
    constexpr int W = decltype(w)::value, S = decltype(s)::value;
    if (g.n_chunks > 1) {
      detail::scan_fwd_kernel<W, S, detail::chunk_for(S), true>
          <<<detail::fwd_blocks(p, g), kScanThreads, 0, stream>>>(p, vec, ws.states, g.n_chunks);
      detail::check_launch("scan_fwd_kernel (checkpoints)");
    }
    const dim3 grid(static_cast<unsigned>(p.ngroups * g.tiles_per_group), static_cast<unsigned>(p.batch));
    detail::scan_bwd_kernel<W, S><<<grid, kScanThreads, 0, stream>>>(p, vec, g.n_chunks, g.tiles_per_group, ws);
    detail::check_launch("scan_bwd_kernel");
  });
  const auto blocks = [](int64_t n) { return static_cast<unsigned>(std::min<int64_t>((n + 255) / 256, 4096)); };
  if (g.tiles_per_group > 1) {
    const int64_t outer = p.batch * p.ngroups, inner = p.dstate * p.seqlen;
    detail::reduce_tiles_kernel<<<blocks(2 * outer * inner), 256, 0, stream>>>(
        ws.dB_part, ws.dC_part, static_cast<float*>(p.dB_ptr), static_cast<float*>(p.dC_ptr), outer,
        g.tiles_per_group, inner);
    detail::check_launch("reduce_tiles_kernel");
  }
  detail::reduce_batch_kernel<<<blocks(p.dim * p.dstate + 2 * p.dim), 256, 0, stream>>>(p, ws);
  detail::check_launch("reduce_batch_kernel");
}

}  // namespace mdqn::ops::cuda
