// Backward launcher of the float32 selective scan: checkpoint pass (when the sequence spans more
// than one register chunk), gradient pass, then the fixed-order reductions over blocks and batch
// (selective_scan_bwd_launch.cuh), on the caller's stream.
#include "models/ops/selective_scan/selective_scan_bwd_launch.cuh"

namespace mdqn::ops::cuda {

void launch_bwd_f32(const SelectiveScanBwdParams& p, const ScanBwdWorkspace& ws, CUstream_st* stream) {
  detail::run_bwd_f32(p, ws, detail::StreamLaunch{stream});
}

}  // namespace mdqn::ops::cuda
