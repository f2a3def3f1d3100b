// Forward launcher of the float32 selective scan. Three kernels (spec §5.9): short sequences (the RL
// regime) run the per-row sequential kernel of selective_scan_kernel.cuh; long ones with N <= 16 the
// one-thread-per-row kernel of selective_scan_rows.cuh when there are rows enough to fill the GPU
// (once kRowsFwdByDefault is on), else the time-parallel chunked kernel of selective_scan_chunked.cuh.
// This file makes the choice; selective_scan_fwd_launch.cuh launches it.
#include <cstdlib>
#include <cstring>

#include "models/ops/selective_scan/selective_scan_fwd_launch.cuh"

namespace mdqn::ops::cuda {

FwdKernel fwd_kernel_for(const SelectiveScanParams& p, int sm_count) {
  if (p.dstate > detail::kCkNMax || p.batch > 65535) return FwdKernel::kSequential;
  // MDQN_SCAN_FWD=seq|chunked|rows forces a kernel: the benchmark's kernel comparisons and the tests
  // that run every kernel at every length use it. Read per call (a getenv is far below a launch).
  if (const char* f = std::getenv("MDQN_SCAN_FWD"); f && *f) {
    if (std::strcmp(f, "chunked") == 0) return FwdKernel::kChunked;
    if (std::strcmp(f, "rows") == 0) return FwdKernel::kRows;
    if (std::strcmp(f, "seq") == 0) return FwdKernel::kSequential;
  }
  if (p.seqlen < kChunkedFwdMinLen) return FwdKernel::kSequential;
  const bool wide = p.batch * p.dim >= kRowsFwdMinRowsPerSm * sm_count;
  return kRowsFwdByDefault && wide ? FwdKernel::kRows : FwdKernel::kChunked;
}

namespace {

// The current device's SM count, asked once per device.
int current_sm_count() {
  static int cached[64] = {};
  int dev = 0;
  if (cudaGetDevice(&dev) != cudaSuccess || dev < 0 || dev >= 64) return 132;
  if (cached[dev] == 0) {
    int n = 0;
    cached[dev] = cudaDeviceGetAttribute(&n, cudaDevAttrMultiProcessorCount, dev) == cudaSuccess && n > 0 ? n : 132;
  }
  return cached[dev];
}

}  // namespace

int chunked_fwd_variant() {
  if (const char* v = std::getenv("MDQN_SCAN_CK_VARIANT"); v && *v >= '0' && *v <= '2' && !v[1]) return *v - '0';
  return kChunkedFwdVariant;
}

bool rows_fwd_poly() {
  if (const char* v = std::getenv("MDQN_SCAN_RW_POLY"); v && (*v == '0' || *v == '1') && !v[1]) return *v == '1';
  return kRowsFwdPoly;
}

void launch_fwd_f32(const SelectiveScanParams& p, CUstream_st* stream) {
  const detail::FwdChoice choice{fwd_kernel_for(p, current_sm_count()), chunked_fwd_variant(), rows_fwd_poly()};
  detail::run_fwd_f32(p, choice, detail::StreamLaunch{stream});
}

}  // namespace mdqn::ops::cuda
