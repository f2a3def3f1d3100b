// Population LSTM: the input projection of all steps in one batched GEMM, then one GEMM per step.
#include "models/lstm.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace mdqn::models {

PopLstmImpl::PopLstmImpl(int64_t members, int64_t input_size, int64_t hidden, int64_t num_layers)
    : members_(members), input_size_(input_size), hidden_(hidden), num_layers_(num_layers) {
  for (const auto& [what, v] : {std::pair<const char*, int64_t>{"members", members}, {"input_size", input_size},
                                {"lstm.hidden", hidden}, {"lstm.num_layers", num_layers}})
    if (v < 1) throw std::invalid_argument(std::string("LSTM: ") + what + " must be >= 1, got " + std::to_string(v));
  torch::NoGradGuard no_grad;
  const double bound = 1.0 / std::sqrt(static_cast<double>(hidden));
  for (int64_t l = 0; l < num_layers; ++l) {
    const std::string k = std::to_string(l);
    const int64_t in = l == 0 ? input_size : hidden;
    w_ih_.push_back(register_parameter("weight_ih_l" + k, torch::empty({members, 4 * hidden, in})));
    w_hh_.push_back(register_parameter("weight_hh_l" + k, torch::empty({members, 4 * hidden, hidden})));
    b_ih_.push_back(register_parameter("bias_ih_l" + k, torch::empty({members, 4 * hidden})));
    b_hh_.push_back(register_parameter("bias_hh_l" + k, torch::empty({members, 4 * hidden})));
    for (torch::Tensor* t : {&w_ih_.back(), &w_hh_.back(), &b_ih_.back(), &b_hh_.back()}) t->uniform_(-bound, bound);
  }
}

torch::Tensor PopLstmImpl::run_layer(int64_t layer, const torch::Tensor& x, bool all_steps) {
  const int64_t P = members_, B = x.size(1), T = x.size(2), H = hidden_, in = x.size(3);
  // x W_ih^T + b_ih + b_hh for every step at once: (P, B, T, 4H).
  const torch::Tensor xg = torch::baddbmm((b_ih_[layer] + b_hh_[layer]).unsqueeze(1), x.reshape({P, B * T, in}),
                                          w_ih_[layer].transpose(1, 2))
                               .view({P, B, T, 4 * H});
  const torch::Tensor w_hh_t = w_hh_[layer].transpose(1, 2);
  torch::Tensor h, c;
  std::vector<torch::Tensor> steps;
  for (int64_t t = 0; t < T; ++t) {
    // The zero initial state contributes nothing at t = 0: its GEMM is skipped.
    const torch::Tensor gates = t == 0 ? xg.select(2, 0) : torch::baddbmm(xg.select(2, t), h, w_hh_t);
    const std::vector<torch::Tensor> g = gates.chunk(4, 2);  // i, f, g, o
    const torch::Tensor i = torch::sigmoid(g[0]), cand = torch::tanh(g[2]), o = torch::sigmoid(g[3]);
    c = t == 0 ? i * cand : torch::sigmoid(g[1]) * c + i * cand;
    h = o * torch::tanh(c);
    if (all_steps) steps.push_back(h);
  }
  return all_steps ? torch::stack(steps, 2) : h;
}

torch::Tensor PopLstmImpl::forward_last(const torch::Tensor& x) {
  TORCH_CHECK(x.dim() == 4 && x.size(0) == members_ && x.size(3) == input_size_ && x.size(2) >= 1,
              "LSTM: input must have shape (P = ", members_, ", B, T >= 1, ", input_size_, "), got ", x.sizes());
  torch::Tensor y = x;
  for (int64_t l = 0; l < num_layers_; ++l) y = run_layer(l, y, /*all_steps=*/l + 1 < num_layers_);
  return y;
}

}  // namespace mdqn::models
