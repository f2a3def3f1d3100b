// Plain and dueling Q heads.
#include "models/q_head.h"

#include <stdexcept>
#include <string>

#include "models/population_layers.h"

namespace mdqn::models {
namespace {

torch::nn::Sequential mlp(int64_t members, int64_t in, const std::vector<int64_t>& hidden, int64_t out) {
  torch::nn::Sequential s;
  for (int64_t h : hidden) {
    if (h < 1) throw std::invalid_argument("QHead: head_hidden widths must be >= 1, got " + std::to_string(h));
    s->push_back(PopLinear(members, in, h));
    s->push_back(torch::nn::ReLU());
    in = h;
  }
  s->push_back(PopLinear(members, in, out));
  return s;
}

}  // namespace

QHeadImpl::QHeadImpl(int64_t in_features, const std::vector<int64_t>& hidden, int64_t num_actions, bool dueling,
                     int64_t members)
    : dueling_(dueling) {
  if (num_actions < 1) throw std::invalid_argument("QHead: num_actions must be >= 1, got " + std::to_string(num_actions));
  // The advantage stream of a dueling head has the same shape as the plain head, so it reuses "q".
  q_ = register_module("q", mlp(members, in_features, hidden, num_actions));
  if (dueling_) value_ = register_module("value", mlp(members, in_features, hidden, 1));
}

torch::Tensor QHeadImpl::forward(const torch::Tensor& latent) {
  torch::Tensor q = q_->forward(latent);
  if (!dueling_) return q;
  return value_->forward(latent) + q - q.mean(-1, /*keepdim=*/true);
}

}  // namespace mdqn::models
