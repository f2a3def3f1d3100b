#pragma once
// The LSTM of P population members: each member's weights on the leading axis, stepped over T with
// batched GEMMs. cuDNN's fused LSTM holds one set of weights for the whole batch, so it cannot run a
// population; at the agent's T <= 10 the step loop costs about what LibTorch's CPU LSTM does.
#include <torch/torch.h>

#include <cstdint>

namespace mdqn::models {

/// torch::nn::LSTM's maths, gate order (i, f, g, o) and parameter names (weight_ih_l{k} (P, 4H, in),
/// weight_hh_l{k} (P, 4H, H), bias_ih_l{k}, bias_hh_l{k} (P, 4H)), batch first, zero initial state.
/// Each member is initialised like torch::nn::LSTM: every tensor U(-1/sqrt(H), 1/sqrt(H)), in the
/// order above, layer by layer.
class PopLstmImpl : public torch::nn::Module {
 public:
  PopLstmImpl(int64_t members, int64_t input_size, int64_t hidden, int64_t num_layers);
  /// x (P, B, T, input_size) -> the last layer's output at the last step, (P, B, hidden).
  torch::Tensor forward_last(const torch::Tensor& x);

  int64_t hidden() const { return hidden_; }

 private:
  /// One layer over the sequence: every step's h as (P, B, T, H) when `all_steps`, else the last, (P, B, H).
  torch::Tensor run_layer(int64_t layer, const torch::Tensor& x, bool all_steps);

  int64_t members_, input_size_, hidden_, num_layers_;
  std::vector<torch::Tensor> w_ih_, w_hh_, b_ih_, b_hh_;
};
TORCH_MODULE(PopLstm);

}  // namespace mdqn::models
