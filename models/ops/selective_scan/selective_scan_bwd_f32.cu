// Backward launcher of the float32 selective scan: checkpoint pass (when the sequence spans more
// than one register chunk), gradient pass, then the fixed-order reductions over blocks and batch
// (selective_scan_bwd_launch.cuh), on the caller's stream.
#include "models/ops/selective_scan/selective_scan_bwd_launch.cuh"
#include "models/ops/selective_scan/selective_scan_env.h"

namespace mdqn::ops::cuda {

bool bwd_poly_decay() {
  const int c = env_choice("MDQN_SCAN_BWD_DECAY", {"poly", "sfu"});
  return c < 0 ? kBwdPolyDecay : c == 0;
}

void launch_bwd_f32(const SelectiveScanBwdParams& p, const ScanBwdWorkspace& ws, CUstream_st* stream) {
  detail::run_bwd_f32(p, ws, detail::StreamLaunch{stream}, bwd_poly_decay());
}

}  // namespace mdqn::ops::cuda
