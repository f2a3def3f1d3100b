// Backward launcher of the float32 selective scan: checkpoint pass (when the sequence spans more
// than one register chunk), gradient pass, then the fixed-order reductions over blocks and batch
// (selective_scan_bwd_launch.cuh), on the caller's stream.
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "models/ops/selective_scan/selective_scan_bwd_launch.cuh"

namespace mdqn::ops::cuda {

bool bwd_poly_decay() {
  const char* v = std::getenv("MDQN_SCAN_BWD_DECAY");
  if (!v || !*v) return kBwdPolyDecay;
  if (std::strcmp(v, "poly") == 0 || std::strcmp(v, "sfu") == 0) return *v == 'p';
  throw std::runtime_error(std::string("MDQN_SCAN_BWD_DECAY: expected poly or sfu, got '") + v + "'");
}

void launch_bwd_f32(const SelectiveScanBwdParams& p, const ScanBwdWorkspace& ws, CUstream_st* stream) {
  detail::run_bwd_f32(p, ws, detail::StreamLaunch{stream}, bwd_poly_decay());
}

}  // namespace mdqn::ops::cuda
