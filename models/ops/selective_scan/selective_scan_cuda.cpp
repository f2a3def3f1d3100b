// CUDA glue of ops::selective_scan: device guard, the current stream, scratch buffers from the
// caching allocator (stream-ordered, so freeing them on return is safe), and CUDA errors turned into
// c10::Error. Built only when MDQN_HAS_CUDA_OPS.
#include "models/ops/selective_scan/selective_scan_cuda.h"

#include <ATen/cuda/CUDAContext.h>
#include <c10/cuda/CUDAGuard.h>
#include <torch/torch.h>

#include <stdexcept>

namespace mdqn::ops::cuda {
namespace {

// The kernels address channel d of u, delta, z, out (and the backward's dout, du, ddelta, dz) as
// d * X_d_stride: one (batch, dim, seqlen) layout, whose group stride is dim_per_group * X_d_stride.
// A population's per-member layout never reaches them (selective_scan_population composes through
// the classic op on CUDA).
bool one_layout(const SelectiveScanParams& p, int64_t group_stride, int64_t d_stride) {
  return group_stride == p.dim_per_group * d_stride;
}

void check_layout(const SelectiveScanParams& p) {
  TORCH_INTERNAL_ASSERT(
      one_layout(p, p.u_group_stride, p.u_d_stride) && one_layout(p, p.delta_group_stride, p.delta_d_stride) &&
          one_layout(p, p.z_group_stride, p.z_d_stride) && one_layout(p, p.out_group_stride, p.out_d_stride),
      "selective_scan: the CUDA kernels need group strides of dim_per_group channel strides");
}

void check_layout(const SelectiveScanBwdParams& p) {
  check_layout(static_cast<const SelectiveScanParams&>(p));
  TORCH_INTERNAL_ASSERT(
      one_layout(p, p.dout_group_stride, p.dout_d_stride) && one_layout(p, p.du_group_stride, p.du_d_stride) &&
          one_layout(p, p.ddelta_group_stride, p.ddelta_d_stride) && one_layout(p, p.dz_group_stride, p.dz_d_stride),
      "selective_scan: the CUDA backward needs group strides of dim_per_group channel strides");
}

}  // namespace

void selective_scan_fwd(const SelectiveScanParams& p, int device) {
  check_layout(p);
  const c10::cuda::CUDAGuard guard(static_cast<c10::DeviceIndex>(device));
  try {
    launch_fwd_f32(p, at::cuda::getCurrentCUDAStream().stream());
  } catch (const std::runtime_error& e) {
    TORCH_CHECK(false, e.what());
  }
}

void selective_scan_bwd(const SelectiveScanBwdParams& p, int device) {
  check_layout(p);
  const c10::cuda::CUDAGuard guard(static_cast<c10::DeviceIndex>(device));
  const ScanBwdWorkspaceSizes sizes = bwd_workspace_sizes(p);
  // One allocation for all scratch buffers (fewer allocator calls per step at RL sizes); each part
  // starts on a 16-byte boundary. Every element a kernel reads is written first by an earlier one.
  const auto round4 = [](int64_t n) { return (n + 3) / 4 * 4; };
  const int64_t n_states = round4(sizes.states), n_bc = round4(sizes.bc_part), n_row = round4(sizes.row_part);
  const int64_t n_d = round4(p.dD_ptr ? p.batch * p.dim : 0), n_db = round4(p.ddelta_bias_ptr ? p.batch * p.dim : 0);
  torch::Tensor scratch = torch::empty({n_states + 2 * n_bc + n_row + n_d + n_db},
                                       torch::TensorOptions().dtype(torch::kFloat32).device(torch::kCUDA, device));
  float* base = scratch.data_ptr<float>();
  const auto take = [&base](int64_t n) {
    float* q = n > 0 ? base : nullptr;
    base += n;
    return q;
  };
  ScanBwdWorkspace ws;
  ws.states = take(n_states);
  ws.dB_part = take(n_bc), ws.dC_part = take(n_bc);
  ws.dA_part = take(n_row), ws.dD_part = take(n_d), ws.ddelta_bias_part = take(n_db);
  try {
    launch_bwd_f32(p, ws, at::cuda::getCurrentCUDAStream().stream());
  } catch (const std::runtime_error& e) {
    TORCH_CHECK(false, e.what());
  }
}

}  // namespace mdqn::ops::cuda
