// Stacked per-member layers: batched GEMMs, grouped convolutions and per-member affines.
#include "models/population_layers.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace mdqn::models {
namespace {

void require_positive(const char* layer, const char* what, int64_t v) {
  if (v < 1) throw std::invalid_argument(std::string(layer) + ": " + what + " must be >= 1, got " + std::to_string(v));
}

std::vector<int64_t> with_last(c10::IntArrayRef sizes, int64_t last) {
  std::vector<int64_t> s(sizes.begin(), sizes.end());
  s.back() = last;
  return s;
}

// (P, ..., F) -> (P, rows, F) without a copy when the leading dims merge (they do for every caller).
// A (P, rows, F) input is used as it is: at RL sizes each view op is host time in every step.
torch::Tensor as_rows(const torch::Tensor& x, int64_t features, const char* who) {
  TORCH_CHECK(x.dim() >= 2 && x.size(-1) == features, who, ": input must have shape (P, ..., ", features, "), got ",
              x.sizes());
  return x.dim() == 3 ? x : x.reshape({x.size(0), -1, features});
}

// The GEMM's (P, rows, out) result in the input's leading shape.
torch::Tensor like_input(const torch::Tensor& y, const torch::Tensor& x) {
  return x.dim() == 3 ? y : y.view(with_last(x.sizes(), y.size(-1)));
}

}  // namespace

torch::Tensor per_member(const torch::Tensor& t, const torch::Tensor& x) {
  std::vector<int64_t> shape(static_cast<size_t>(x.dim()), 1);
  shape.front() = t.size(0);
  shape.back() = t.size(1);
  return t.view(shape);
}

PopLinearImpl::PopLinearImpl(int64_t members, int64_t in_features, int64_t out_features, bool with_bias) {
  require_positive("PopLinear", "members", members);
  require_positive("PopLinear", "in_features", in_features);
  require_positive("PopLinear", "out_features", out_features);
  weight = register_parameter("weight", torch::empty({members, out_features, in_features}));
  if (with_bias) bias = register_parameter("bias", torch::empty({members, out_features}));
  // torch::nn::Linear's reset_parameters: kaiming_uniform(a = sqrt(5)) is U(+-1/sqrt(fan_in)).
  torch::NoGradGuard no_grad;
  const double bound = 1.0 / std::sqrt(static_cast<double>(in_features));
  weight.uniform_(-bound, bound);
  if (with_bias) bias.uniform_(-bound, bound);
}

torch::Tensor PopLinearImpl::forward(const torch::Tensor& x) {
  const torch::Tensor rows = as_rows(x, in_features(), "PopLinear");
  const torch::Tensor y = bias.defined() ? torch::baddbmm(bias.unsqueeze(1), rows, weight.transpose(1, 2))
                                         : torch::bmm(rows, weight.transpose(1, 2));
  return like_input(y, x);
}

torch::Tensor PopLinearImpl::forward_rows(const torch::Tensor& x, int64_t first, int64_t count) {
  TORCH_CHECK(first >= 0 && count >= 1 && first + count <= out_features(), "PopLinear::forward_rows: rows [", first,
              ", ", first + count, ") outside [0, ", out_features(), ")");
  const torch::Tensor rows = as_rows(x, in_features(), "PopLinear");
  const torch::Tensor w = weight.narrow(1, first, count).transpose(1, 2);
  const torch::Tensor y = bias.defined() ? torch::baddbmm(bias.narrow(1, first, count).unsqueeze(1), rows, w)
                                         : torch::bmm(rows, w);
  return like_input(y, x);
}

PopConv2dImpl::PopConv2dImpl(int64_t members, int64_t in_channels, int64_t out_channels, int64_t kernel,
                             int64_t stride)
    : stride_(stride) {
  require_positive("PopConv2d", "members", members);
  require_positive("PopConv2d", "kernel", kernel);
  require_positive("PopConv2d", "stride", stride);
  weight = register_parameter("weight", torch::empty({members, out_channels, in_channels, kernel, kernel}));
  bias = register_parameter("bias", torch::empty({members, out_channels}));
  torch::NoGradGuard no_grad;
  const double bound = 1.0 / std::sqrt(static_cast<double>(in_channels * kernel * kernel));
  weight.uniform_(-bound, bound);
  bias.uniform_(-bound, bound);
}

torch::Tensor PopConv2dImpl::forward(const torch::Tensor& x) {
  const int64_t P = weight.size(0), in = weight.size(2);
  TORCH_CHECK(x.dim() == 5 && x.size(0) == P && x.size(2) == in, "PopConv2d: input must have shape (P = ", P,
              ", N, in = ", in, ", H, W), got ", x.sizes());
  if (P == 1) return torch::conv2d(x[0], weight[0], bias[0], stride_).unsqueeze(0);
  std::vector<torch::Tensor> out;
  out.reserve(static_cast<size_t>(P));
  for (int64_t p = 0; p < P; ++p) out.push_back(torch::conv2d(x[p], weight[p], bias[p], stride_));
  return torch::stack(out);
}

PopLayerNormImpl::PopLayerNormImpl(int64_t members, int64_t features, double eps) : eps_(eps) {
  require_positive("PopLayerNorm", "members", members);
  require_positive("PopLayerNorm", "features", features);
  weight = register_parameter("weight", torch::ones({members, features}));
  bias = register_parameter("bias", torch::zeros({members, features}));
}

torch::Tensor PopLayerNormImpl::forward(const torch::Tensor& x) {
  TORCH_CHECK(x.dim() >= 2 && x.size(0) == weight.size(0) && x.size(-1) == weight.size(1),
              "PopLayerNorm: input must have shape (P = ", weight.size(0), ", ..., ", weight.size(1), "), got ",
              x.sizes());
  const torch::Tensor xhat = torch::layer_norm(x, {x.size(-1)}, {}, {}, eps_);
  return torch::addcmul(per_member(bias, x), xhat, per_member(weight, x));
}

RMSNormImpl::RMSNormImpl(int64_t members, int64_t features, double eps) : eps_(eps) {
  require_positive("RMSNorm", "members", members);
  require_positive("RMSNorm", "features", features);
  weight = register_parameter("weight", torch::ones({members, features}));
}

torch::Tensor RMSNormImpl::forward(const torch::Tensor& x) {
  TORCH_CHECK(x.dim() >= 2 && x.size(0) == weight.size(0) && x.size(-1) == weight.size(1),
              "RMSNorm: input must have shape (P = ", weight.size(0), ", ..., ", weight.size(1), "), got ", x.sizes());
  return x * torch::rsqrt(x.pow(2).mean(-1, /*keepdim=*/true) + eps_) * per_member(weight, x);
}

}  // namespace mdqn::models
