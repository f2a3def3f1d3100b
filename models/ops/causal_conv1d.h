#pragma once
// Depthwise causal conv1d in channels-last layout, the Mamba block's short convolution, as one op
// with a hand-written backward (LibTorch's depthwise conv1d backward loops over channels on CPU).
#include <torch/torch.h>

namespace mdqn::ops {

/// out[b, t, c] = bias[c] + sum_k weight[c, k] * x[b, t - (K - 1) + k, c], with x = 0 before t = 0
/// (nn.Conv1d(C, C, K, groups = C, padding = K - 1) truncated to the first L outputs).
/// x (B, L, C) with any strides as long as the channel stride is 1 (other layouts are copied once),
/// float32 or float64; weight (C, K); bias (C) or none, same dtype and device. Returns (B, L, C)
/// contiguous. Population form (P runs trained in lockstep): x (P, B, L, C), weight (P, C, K), bias
/// (P, C) or none, returns (P, B, L, C) contiguous; member p's channels use weight[p] and bias[p],
/// and the 3-D form is its P = 1 case. Differentiable in x, weight and bias; deterministic (each
/// member's dweight and dbias are summed over its batch rows in a fixed order).
/// CPU tensors use the fused kernels; other devices (CUDA) go through causal_conv1d_composed.
torch::Tensor causal_conv1d(const torch::Tensor& x, const torch::Tensor& weight, const c10::optional<torch::Tensor>& bias);

/// The same function from plain tensor ops (autograd backward), on any device, in both forms.
torch::Tensor causal_conv1d_composed(const torch::Tensor& x, const torch::Tensor& weight,
                                     const c10::optional<torch::Tensor>& bias);

}  // namespace mdqn::ops
