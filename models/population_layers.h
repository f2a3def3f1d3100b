#pragma once
// Layers that hold the parameters of P population members stacked on a leading axis and compute all
// P at once. Activations carry the member axis first, (P, ..., features), and member p's rows only
// ever meet member p's parameters, so P members train exactly as P separate networks would. P = 1 is
// the single run: every model is built from these layers, with no second implementation.
#include <torch/torch.h>

#include <cstdint>

namespace mdqn::models {

/// P stacked Linear layers: weight (P, out, in), bias (P, out). x (P, ..., in) -> (P, ..., out) as
/// one batched GEMM. Each member is initialised like torch::nn::Linear (weight, then bias, both
/// U(-1/sqrt(in), 1/sqrt(in))).
class PopLinearImpl : public torch::nn::Module {
 public:
  PopLinearImpl(int64_t members, int64_t in_features, int64_t out_features, bool bias = true);
  torch::Tensor forward(const torch::Tensor& x);
  /// Output features [first, first + count) only: the same values as forward()'s, for callers that
  /// need a slice (the Mamba block's last-step gate).
  torch::Tensor forward_rows(const torch::Tensor& x, int64_t first, int64_t count);

  int64_t members() const { return weight.size(0); }
  int64_t in_features() const { return weight.size(2); }
  int64_t out_features() const { return weight.size(1); }

  torch::Tensor weight, bias;  ///< bias undefined when built without one
};
TORCH_MODULE(PopLinear);

/// P stacked Conv2d layers (no padding, square kernel): weight (P, out, in, k, k), bias (P, out).
/// x (P, N, in, H, W) -> (P, N, out, H', W'): member p's images through member p's filters, one
/// convolution per member. (One grouped convolution with groups = P does the same arithmetic, but
/// its kernels sum in another order than an ungrouped one's, so a member would drift from its
/// single run by float rounding; per-member calls keep it bit for bit. Each is large at Atari sizes.)
/// Each member is initialised like torch::nn::Conv2d (U(-1/sqrt(fan_in), 1/sqrt(fan_in)),
/// fan_in = in * k * k).
class PopConv2dImpl : public torch::nn::Module {
 public:
  PopConv2dImpl(int64_t members, int64_t in_channels, int64_t out_channels, int64_t kernel, int64_t stride);
  torch::Tensor forward(const torch::Tensor& x);

  torch::Tensor weight, bias;

 private:
  int64_t stride_;
};
TORCH_MODULE(PopConv2d);

/// P stacked LayerNorms over the last dimension, weight (P, F) = 1 and bias (P, F) = 0 at init.
/// x (P, ..., F) -> normalised, then member p's affine.
class PopLayerNormImpl : public torch::nn::Module {
 public:
  PopLayerNormImpl(int64_t members, int64_t features, double eps = 1e-5);
  torch::Tensor forward(const torch::Tensor& x);

  torch::Tensor weight, bias;

 private:
  double eps_;
};
TORCH_MODULE(PopLayerNorm);

/// RMSNorm per member: x * (mean(x^2) + eps)^-1/2 * weight[p] over the last dimension; weight (P, F)
/// starts at ones.
class RMSNormImpl : public torch::nn::Module {
 public:
  RMSNormImpl(int64_t members, int64_t features, double eps = 1e-5);
  torch::Tensor forward(const torch::Tensor& x);

  torch::Tensor weight;

 private:
  double eps_;
};
TORCH_MODULE(RMSNorm);

/// `t` (P, F) viewed so that it broadcasts against x (P, ..., F): (P, 1, ..., 1, F).
torch::Tensor per_member(const torch::Tensor& t, const torch::Tensor& x);

}  // namespace mdqn::models
