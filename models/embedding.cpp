// Shared per-time-step input embedding: MLP for vector observations, Nature CNN for pixel frames.
#include "models/embedding.h"

#include <numeric>
#include <stdexcept>
#include <string>

namespace mdqn::models {
namespace {

std::string shape_str(const std::vector<int64_t>& s) {
  std::string r = "(";
  for (size_t i = 0; i < s.size(); ++i) r += (i ? ", " : "") + std::to_string(s[i]);
  return r + ")";
}

int64_t conv_out(int64_t in, int64_t kernel, int64_t stride) { return (in - kernel) / stride + 1; }

}  // namespace

InputEmbeddingImpl::InputEmbeddingImpl(const EmbeddingConfig& cfg, std::vector<int64_t> obs_shape, int64_t d_model,
                                       int64_t members)
    : kind_(cfg.kind), obs_shape_(std::move(obs_shape)), d_model_(d_model), members_(members) {
  if (obs_shape_.empty())
    throw std::invalid_argument("InputEmbedding: obs_shape must have at least one dimension, got ()");
  for (int64_t s : obs_shape_)
    if (s < 1) throw std::invalid_argument("InputEmbedding: obs_shape must be positive, got " + shape_str(obs_shape_));
  if (d_model < 1) throw std::invalid_argument("InputEmbedding: d_model must be >= 1, got " + std::to_string(d_model));
  net_ = torch::nn::Sequential();
  if (kind_ == "mlp") {
    int64_t in = std::accumulate(obs_shape_.begin(), obs_shape_.end(), int64_t{1}, std::multiplies<int64_t>());
    for (int64_t h : cfg.hidden) {
      if (h < 1) throw std::invalid_argument("InputEmbedding: embedding.hidden must be >= 1, got " + std::to_string(h));
      net_->push_back(PopLinear(members, in, h));
      net_->push_back(torch::nn::ReLU());
      in = h;
    }
    net_->push_back(PopLinear(members, in, d_model));
    net_->push_back(torch::nn::ReLU());
  } else if (kind_ == "nature_cnn") {
    if (obs_shape_.size() != 2 && obs_shape_.size() != 3)
      throw std::invalid_argument("InputEmbedding: nature_cnn expects obs_shape (H, W) or (C, H, W), got " +
                                  shape_str(obs_shape_));
    const int64_t channels = obs_shape_.size() == 3 ? obs_shape_[0] : 1;
    const int64_t H = obs_shape_[obs_shape_.size() - 2], W = obs_shape_.back();
    const int64_t h3 = conv_out(conv_out(conv_out(H, 8, 4), 4, 2), 3, 1);
    const int64_t w3 = conv_out(conv_out(conv_out(W, 8, 4), 4, 2), 3, 1);
    if (H < 36 || W < 36 || h3 < 1 || w3 < 1)
      throw std::invalid_argument("InputEmbedding: nature_cnn needs frames of at least 36x36, got " +
                                  shape_str(obs_shape_));
    convs_ = {PopConv2d(members, channels, 32, 8, 4), PopConv2d(members, 32, 64, 4, 2), PopConv2d(members, 64, 64, 3, 1)};
    proj_ = PopLinear(members, 64 * h3 * w3, d_model);  // 3136 features for 84x84
    for (const PopConv2d& conv : convs_) net_->push_back(conv), net_->push_back(torch::nn::ReLU());
    net_->push_back(torch::nn::Flatten());
    net_->push_back(proj_);
    net_->push_back(torch::nn::ReLU());
  } else {
    throw std::invalid_argument("InputEmbedding: embedding.kind must be mlp or nature_cnn, got '" + kind_ + "'");
  }
  register_module("net", net_);
}

torch::Tensor InputEmbeddingImpl::forward(const torch::Tensor& x) {
  const int64_t obs_dims = static_cast<int64_t>(obs_shape_.size());
  TORCH_CHECK(x.dim() == obs_dims + 3 && x.size(0) == members_ && x.sizes().slice(3) == c10::IntArrayRef(obs_shape_),
              "InputEmbedding: input must have shape (P = ", members_, ", B, T, ", shape_str(obs_shape_).substr(1),
              ", got ", x.sizes());
  const int64_t P = members_, B = x.size(1), T = x.size(2);
  if (kind_ == "mlp") return net_->forward(x.reshape({P, B, T, -1}).to(torch::kFloat32));
  // Each frame goes through the CNN on its own: time folds into the batch.
  const int64_t C = obs_dims == 3 ? obs_shape_[0] : 1, H = obs_shape_[obs_dims - 2], W = obs_shape_.back();
  torch::Tensor frames = x.reshape({P, B * T, C, H, W}).to(torch::kFloat32) * (1.0 / 255.0);
  for (PopConv2d& conv : convs_) frames = torch::relu(conv->forward(frames));
  return torch::relu(proj_->forward(frames.flatten(2))).view({P, B, T, d_model_});
}

}  // namespace mdqn::models
