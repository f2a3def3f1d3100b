#pragma once
// Q head on the encoder latent: an MLP, or a dueling head (Wang et al. 2016) with value and
// advantage streams of the same widths.
#include <torch/torch.h>

#include <cstdint>
#include <vector>

namespace mdqn::models {

/// hidden = {} gives one Linear(in -> num_actions) (the paper's highway / LunarLander head).
/// Dueling: Q = V + A - mean_a A, each stream Linear/ReLU over `hidden` then a final Linear.
/// Holds `members` stacked copies (population_layers.h).
class QHeadImpl : public torch::nn::Module {
 public:
  QHeadImpl(int64_t in_features, const std::vector<int64_t>& hidden, int64_t num_actions, bool dueling,
            int64_t members = 1);
  /// latent (P, B, in_features) -> Q (P, B, num_actions)
  torch::Tensor forward(const torch::Tensor& latent);

 private:
  bool dueling_;
  torch::nn::Sequential q_{nullptr}, value_{nullptr};
};
TORCH_MODULE(QHead);

}  // namespace mdqn::models
