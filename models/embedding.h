#pragma once
// The input embedding shared by every encoder kind: applied to each time step independently, so only
// the temporal encoder differs between models.
#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "models/model_config.h"
#include "models/population_layers.h"

namespace mdqn::models {

/// "mlp": flattened observation -> hidden... -> d_model, ReLU after every layer (the authors' MLP
/// 25 -> 256 -> 128). "nature_cnn": frames (H, W) or (C, H, W) in 0..255 (uint8 or float) are scaled
/// by 1/255 and go through the Nature DQN conv stack, then Linear(features -> d_model) + ReLU.
/// Holds `members` stacked copies (population_layers.h).
class InputEmbeddingImpl : public torch::nn::Module {
 public:
  /// Throws std::invalid_argument for an unknown kind, an empty/non-positive obs_shape, or frames too
  /// small for the conv stack (it needs H, W >= 36).
  InputEmbeddingImpl(const EmbeddingConfig& cfg, std::vector<int64_t> obs_shape, int64_t d_model, int64_t members = 1);

  /// x (P, B, T, *obs_shape) -> (P, B, T, d_model), float32.
  torch::Tensor forward(const torch::Tensor& x);

  const std::vector<int64_t>& obs_shape() const { return obs_shape_; }

 private:
  std::string kind_;
  std::vector<int64_t> obs_shape_;
  int64_t d_model_;
  int64_t members_;
  /// mlp: PopLinear, ReLU, ... ; nature_cnn: PopConv2d, ReLU (x3), Flatten, PopLinear, ReLU (the
  /// torch::nn layout, so parameter names stay net.0, net.2, net.4, net.7).
  torch::nn::Sequential net_{nullptr};
  std::vector<PopConv2d> convs_;  ///< nature_cnn: handles of net_'s layers, for the grouped forward
  PopLinear proj_{nullptr};
};
TORCH_MODULE(InputEmbedding);

}  // namespace mdqn::models
