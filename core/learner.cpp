#include "core/learner.h"

#include <cmath>

namespace mdqn::core {

namespace {
std::unique_ptr<FlatAdam> make_optimizer(const AgentConfig& c, models::QNetwork& net) {
  FlatAdamOptions o;
  o.lr = c.lr;
  o.eps = c.adam_eps;
  o.amsgrad = c.amsgrad;
  o.decoupled_weight_decay = c.optimizer == "adamw";
  o.weight_decay = o.decoupled_weight_decay ? c.weight_decay : 0.0;  // Adam here is weight-decay free
  return std::make_unique<FlatAdam>(net->parameters(), o);
}
}  // namespace

Learner::Learner(const AgentConfig& cfg, models::QNetwork online, models::QNetwork target, torch::Device device)
    : cfg_(cfg), online_(std::move(online)), target_(std::move(target)), device_(device) {
  target_->eval();
  for (auto& p : target_->parameters()) p.set_requires_grad(false);
  optimizer_ = make_optimizer(cfg_, online_);
}

UpdateStats Learner::update(const replay::Batch& b) {
  online_->train();
  // Both batches of sequences go through the networks with the CURRENT weights (FSSR).
  torch::Tensor q_all = online_->forward(b.obs);
  torch::Tensor q = q_all.gather(1, b.actions.unsqueeze(1)).squeeze(1);
  torch::Tensor target;
  {
    torch::NoGradGuard no_grad;
    torch::Tensor next_q;
    if (cfg_.double_dqn) {
      torch::Tensor best = online_->forward(b.next_obs).argmax(1, /*keepdim=*/true);
      next_q = target_->forward(b.next_obs).gather(1, best).squeeze(1);
    } else {
      next_q = std::get<0>(target_->forward(b.next_obs).max(1));
    }
    target = b.rewards + b.bootstrap * next_q;
  }
  torch::Tensor td = q - target;
  torch::Tensor per_sample = torch::huber_loss(q, target, at::Reduction::None, cfg_.huber_delta);
  torch::Tensor loss = (b.weights * per_sample).mean();
  optimizer_->zero_flat_grad();
  loss.backward();
  UpdateStats s;
  // Global norm over the flat gradient buffer (one op); clipped only when grad_clip > 0.
  s.grad_norm = optimizer_->clip_grad_norm(cfg_.grad_clip);
  // One host sync for the three tensor checks (loss.item() below syncs anyway); checked before the
  // optimizer step so a fault never reaches the weights.
  const torch::Tensor finite =
      torch::stack({torch::isfinite(q).all(), torch::isfinite(target).all(), torch::isfinite(loss)}).to(torch::kCPU);
  const char* names[] = {"Q-values", "TD targets", "TD loss"};
  for (int i = 0; i < 3 && s.non_finite.empty(); ++i)
    if (!finite[i].item<bool>()) s.non_finite = names[i];
  if (s.non_finite.empty() && !std::isfinite(s.grad_norm)) s.non_finite = "gradient norm";
  s.loss = loss.item<double>();
  s.mean_q = q.mean().item<double>();
  torch::Tensor abs_td = td.detach().abs().to(torch::kCPU, torch::kDouble).contiguous();
  s.abs_td.assign(abs_td.data_ptr<double>(), abs_td.data_ptr<double>() + abs_td.numel());
  for (double p : s.abs_td)
    if (s.non_finite.empty() && !std::isfinite(p)) s.non_finite = "priorities";
  if (s.non_finite.empty()) optimizer_->step();
  return s;
}

void Learner::sync_target() { models::copy_parameters(*online_, *target_, cfg_.tau); }

}  // namespace mdqn::core
