// Forward launcher of the float32 selective scan. Two kernels: short sequences (the RL regime) and
// N > 16 run the per-row sequential kernel of selective_scan_kernel.cuh, long ones with N <= 16 the
// time-parallel chunked kernel of selective_scan_chunked.cuh. This file makes the choice;
// selective_scan_fwd_launch.cuh launches it.
#include <atomic>

#include "models/ops/selective_scan/selective_scan_fwd_launch.cuh"

namespace mdqn::ops::cuda {

namespace {
// -1: the shape rule; else the FwdKernel forced by force_fwd_kernel.
std::atomic<int> forced_kernel{-1};
}  // namespace

FwdKernel fwd_kernel_for(const SelectiveScanParams& p) {
  if (p.dstate > detail::kCkNMax || p.batch > 65535) return FwdKernel::kSequential;
  const int forced = forced_kernel.load(std::memory_order_relaxed);
  if (forced >= 0) return static_cast<FwdKernel>(forced);
  return p.seqlen < kChunkedFwdMinLen ? FwdKernel::kSequential : FwdKernel::kChunked;
}

void force_fwd_kernel(std::optional<FwdKernel> kernel) {
  forced_kernel.store(kernel ? static_cast<int>(*kernel) : -1, std::memory_order_relaxed);
}

void launch_fwd_f32(const SelectiveScanParams& p, CUstream_st* stream) {
  detail::run_fwd_f32(p, fwd_kernel_for(p), detail::StreamLaunch{stream});
}

}  // namespace mdqn::ops::cuda
