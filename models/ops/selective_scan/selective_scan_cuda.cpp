// CUDA glue of ops::selective_scan: device guard, the current stream, scratch buffers from the
// caching allocator (stream-ordered, so freeing them on return is safe), and CUDA errors turned into
// c10::Error. Built only when MDQN_HAS_CUDA_OPS.
#include "models/ops/selective_scan/selective_scan_cuda.h"

#include <ATen/cuda/CUDAContext.h>
#include <c10/cuda/CUDAGuard.h>
#include <torch/torch.h>

#include <stdexcept>

namespace mdqn::ops::cuda {

void selective_scan_fwd(const SelectiveScanParams& p, int device) {
  const c10::cuda::CUDAGuard guard(static_cast<c10::DeviceIndex>(device));
  try {
    launch_fwd_f32(p, at::cuda::getCurrentCUDAStream().stream());
  } catch (const std::runtime_error& e) {
    TORCH_CHECK(false, e.what());
  }
}

void selective_scan_bwd(const SelectiveScanBwdParams& p, int device) {
  const c10::cuda::CUDAGuard guard(static_cast<c10::DeviceIndex>(device));
  const ScanBwdWorkspaceSizes sizes = bwd_workspace_sizes(p);
  const auto opts = torch::TensorOptions().dtype(torch::kFloat32).device(torch::kCUDA, device);
  const auto scratch = [&](int64_t n) { return torch::empty({n > 0 ? n : 0}, opts); };
  // Every element of each buffer that a kernel reads is written first by an earlier kernel.
  torch::Tensor states = scratch(sizes.states), dB_part = scratch(sizes.bc_part), dC_part = scratch(sizes.bc_part);
  torch::Tensor dA_part = scratch(sizes.row_part);
  torch::Tensor dD_part = scratch(p.dD_ptr ? p.batch * p.dim : 0);
  torch::Tensor ddb_part = scratch(p.ddelta_bias_ptr ? p.batch * p.dim : 0);
  const auto ptr = [](torch::Tensor& t) { return t.numel() > 0 ? t.data_ptr<float>() : nullptr; };
  ScanBwdWorkspace ws;
  ws.states = ptr(states);
  ws.dB_part = ptr(dB_part), ws.dC_part = ptr(dC_part);
  ws.dA_part = ptr(dA_part), ws.dD_part = ptr(dD_part), ws.ddelta_bias_part = ptr(ddb_part);
  try {
    launch_bwd_f32(p, ws, at::cuda::getCurrentCUDAStream().stream());
  } catch (const std::runtime_error& e) {
    TORCH_CHECK(false, e.what());
  }
}

}  // namespace mdqn::ops::cuda
