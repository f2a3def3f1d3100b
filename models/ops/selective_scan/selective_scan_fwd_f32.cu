// Forward launcher of the float32 selective scan. Three kernels (spec §5.9): short sequences (the RL
// regime) run the per-row sequential kernel of selective_scan_kernel.cuh; long ones with N <= 16 the
// one-thread-per-row kernel of selective_scan_rows.cuh when there are rows enough to fill the GPU
// (once kRowsFwdByDefault is on), else the time-parallel chunked kernel of selective_scan_chunked.cuh.
// This file makes the choice; selective_scan_fwd_launch.cuh launches it.
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "models/ops/selective_scan/selective_scan_env.h"
#include "models/ops/selective_scan/selective_scan_fwd_launch.cuh"

namespace mdqn::ops::cuda {

FwdKernel fwd_kernel_for(const SelectiveScanParams& p, int sm_count) {
  if (p.dstate > detail::kCkNMax || p.batch > 65535) return FwdKernel::kSequential;
  // MDQN_SCAN_FWD=seq|chunked|rows forces a kernel: the benchmark's kernel comparisons and the tests
  // that run every kernel at every length use it. Read per call (a getenv is far below a launch).
  // An unknown value is an error (as MDQN_SCAN_ISA's), not a silent fall back to the default.
  switch (env_choice("MDQN_SCAN_FWD", {"seq", "chunked", "rows"})) {
    case 0: return FwdKernel::kSequential;
    case 1: return FwdKernel::kChunked;
    case 2: return FwdKernel::kRows;
    default: break;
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
  const char* v = std::getenv("MDQN_SCAN_CK_VARIANT");
  if (!v || !*v) return kChunkedFwdVariant;
  char* end = nullptr;
  const long n = std::strtol(v, &end, 10);
  if (*v >= '0' && *v <= '9' && !*end && n < kChunkedFwdVariants) return static_cast<int>(n);
  throw std::runtime_error(std::string("MDQN_SCAN_CK_VARIANT: expected 0..") + std::to_string(kChunkedFwdVariants - 1) +
                              ", got '" + v + "'");
}

ChunkedVariantInfo chunked_variant_info(int v) {
  ChunkedVariantInfo info;
  detail::with_chunked_cfg(v, [&](auto cfg) {
    using Cfg = decltype(cfg);
    const auto kernel = &detail::scan_fwd_chunked_kernel<Cfg>;
    // The launcher asks for the largest shared-memory carveout for these; so does the query.
    if constexpr (Cfg::kMaxShared) detail::StreamLaunch{nullptr}.prefer_shared(kernel);
    info.channels_per_block = Cfg::kRows, info.threads = Cfg::kThreads;
    info.steps_per_lane = Cfg::kItems, info.lanes_per_channel = Cfg::kTL;
    cudaFuncAttributes a{};
    if (cudaFuncGetAttributes(&a, kernel) == cudaSuccess)
      info.registers = a.numRegs, info.local_bytes = static_cast<int>(a.localSizeBytes),
      info.static_shared_bytes = static_cast<int>(a.sharedSizeBytes);
    cudaOccupancyMaxActiveBlocksPerMultiprocessor(&info.blocks_per_sm, kernel, Cfg::kThreads, 0);
  });
  return info;
}

bool rows_fwd_poly() {
  const int c = env_choice("MDQN_SCAN_RW_POLY", {"0", "1"});
  return c < 0 ? kRowsFwdPoly : c == 1;
}

void launch_fwd_f32(const SelectiveScanParams& p, CUstream_st* stream) {
  const detail::FwdChoice choice{fwd_kernel_for(p, current_sm_count()), chunked_fwd_variant(), rows_fwd_poly()};
  detail::run_fwd_f32(p, choice, detail::StreamLaunch{stream});
}

}  // namespace mdqn::ops::cuda
