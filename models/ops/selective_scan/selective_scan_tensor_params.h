#pragma once
// The kernels' SelectiveScanParams from an op call's tensors. The op fills its params with it; the
// emulated-kernel tests (tests/models/selective_scan_cuda_emulation_test.cpp) fill theirs with it too,
// so they run the CUDA kernels on exactly what the op would pass them.
#include <torch/torch.h>

#include "models/ops/selective_scan/selective_scan_params.h"

namespace mdqn::ops::detail {

/// Sizes, element strides and pointers of a scan of these tensors, already validated; B and C are
/// (Bsz, N, L), one group, or (Bsz, G, N, L); D, z and delta_bias undefined when absent. out and the
/// backward's fields are left for the caller.
SelectiveScanParams tensor_params(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                                  const torch::Tensor& B, const torch::Tensor& C, const torch::Tensor& D,
                                  const torch::Tensor& z, const torch::Tensor& delta_bias, bool softplus);

}  // namespace mdqn::ops::detail
