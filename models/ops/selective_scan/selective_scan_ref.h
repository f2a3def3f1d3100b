#pragma once
// Readable selective scan built from plain LibTorch ops (mamba-ssm's selective_scan_ref): it
// materialises exp(dt A) and dt B u as (Bsz, D, L, N) tensors and loops over L. Autograd gives its
// gradients. It is the test oracle and the benchmark baseline, never the production path.
#include <torch/torch.h>

namespace mdqn::ops {

/// Same arguments and result as ops::selective_scan (models/ops/selective_scan.h); no input checks
/// beyond what the LibTorch ops do. Computes in the inputs' dtype.
torch::Tensor selective_scan_ref(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                                 const torch::Tensor& B, const torch::Tensor& C,
                                 const c10::optional<torch::Tensor>& D, const c10::optional<torch::Tensor>& z,
                                 const c10::optional<torch::Tensor>& delta_bias, bool delta_softplus);

}  // namespace mdqn::ops
