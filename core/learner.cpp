#include "core/learner.h"

#include <cmath>
#include <stdexcept>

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

Learner::Learner(const AgentConfig& cfg, models::QNetwork online, models::QNetwork target, torch::Device device,
                 bool cuda_graph)
    : cfg_(cfg), online_(std::move(online)), target_(std::move(target)), device_(device) {
  target_->eval();
  for (auto& p : target_->parameters()) p.set_requires_grad(false);
  optimizer_ = make_optimizer(cfg_, online_);
  if (cuda_graph) {
    if (!device_.is_cuda())
      throw std::invalid_argument("run.cuda_graph: true needs run.device: cuda, got " + device_.str());
    graphed_ = std::make_unique<GraphedUpdate>(
        [this](const replay::Batch& b) { return forward_backward(b); }, [this] { optimizer_->zero_flat_grad(); },
        [this] {
          std::vector<torch::Tensor> w;
          for (const auto& p : online_->parameters()) w.push_back(p), w.push_back(p.grad());
          for (const auto& p : target_->parameters()) w.push_back(p);
          for (const auto& t : online_->buffers()) w.push_back(t);
          for (const auto& t : target_->buffers()) w.push_back(t);
          return w;
        });
  }
}

Learner::~Learner() = default;

UpdateTensors Learner::forward_backward(const replay::Batch& b) {
  // Both batches of sequences go through the networks with the CURRENT weights (FSSR).
  torch::Tensor q_all = online_->forward(b.obs);
  UpdateTensors t;
  t.q = q_all.gather(1, b.actions.unsqueeze(1)).squeeze(1);
  {
    torch::NoGradGuard no_grad;
    torch::Tensor next_q;
    if (cfg_.double_dqn) {
      torch::Tensor best = online_->forward(b.next_obs).argmax(1, /*keepdim=*/true);
      next_q = target_->forward(b.next_obs).gather(1, best).squeeze(1);
    } else {
      next_q = std::get<0>(target_->forward(b.next_obs).max(1));
    }
    t.target = b.rewards + b.bootstrap * next_q;
  }
  t.td = t.q - t.target;
  torch::Tensor per_sample = torch::huber_loss(t.q, t.target, at::Reduction::None, cfg_.huber_delta);
  t.loss = (b.weights * per_sample).mean();
  t.loss.backward();
  // Global norm over the flat gradient buffer (one op); clipped only when grad_clip > 0. On the
  // device, so that the host syncs once below (and a CUDA graph can hold the whole step).
  t.grad_norm = optimizer_->clip_grad_norm_on_device(cfg_.grad_clip);
  return t;
}

namespace {
const char* const kCheckedNames[] = {"Q-values", "TD targets", "TD loss"};

// The checks that need only the scalars: the first non-finite of the three flags (1 = all finite), then
// the norm and the priorities.
void finish_checks(UpdateStats& s, const double flags[3]) {
  for (int i = 0; i < 3 && s.non_finite.empty(); ++i)
    if (flags[i] == 0.0) s.non_finite = kCheckedNames[i];
  if (s.non_finite.empty() && !std::isfinite(s.grad_norm)) s.non_finite = "gradient norm";
  for (double p : s.abs_td)
    if (s.non_finite.empty() && !std::isfinite(p)) s.non_finite = "priorities";
}

bool all_finite(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().contiguous();
  const float* p = c.data_ptr<float>();
  for (int64_t i = 0; i < c.numel(); ++i)
    if (!std::isfinite(p[i])) return false;
  return true;
}

UpdateStats summarize_with_one_copy(const UpdateTensors& t) {
  // One host copy for every number the host needs: the finite checks, the norm, the loss, mean Q
  // and |td| per sample (each separate copy would be a device sync).
  const torch::Tensor summary = torch::cat({torch::stack({torch::isfinite(t.q).all(), torch::isfinite(t.target).all(),
                                                          torch::isfinite(t.loss)})
                                                .to(torch::kFloat64),
                                            torch::stack({t.grad_norm, t.loss, t.q.mean()}).to(torch::kFloat64),
                                            t.td.detach().abs().to(torch::kFloat64)})
                                     .to(torch::kCPU);
  const double* v = summary.data_ptr<double>();
  UpdateStats s;
  s.grad_norm = v[3], s.loss = v[4], s.mean_q = v[5];
  s.abs_td.assign(v + 6, v + summary.numel());
  finish_checks(s, v);
  return s;
}

UpdateStats summarize_in_place(const UpdateTensors& t) {
  // On the CPU the tensors are already host memory: read them where they are, without the dozen
  // small ops that gathering them into one copy takes. The same numbers, bit for bit (a test).
  UpdateStats s;
  s.grad_norm = t.grad_norm.item<double>(), s.loss = t.loss.item<double>();
  const double flags[3] = {all_finite(t.q) ? 1.0 : 0.0, all_finite(t.target) ? 1.0 : 0.0,
                           std::isfinite(s.loss) ? 1.0 : 0.0};
  s.mean_q = t.q.detach().mean().item<double>();
  const torch::Tensor td = t.td.detach().contiguous();
  const float* p = td.data_ptr<float>();
  s.abs_td.resize(static_cast<size_t>(td.numel()));
  for (int64_t i = 0; i < td.numel(); ++i) s.abs_td[static_cast<size_t>(i)] = std::abs(static_cast<double>(p[i]));
  finish_checks(s, flags);
  return s;
}
}  // namespace

UpdateStats summarize_update(const UpdateTensors& t, bool one_device_copy) {
  return one_device_copy ? summarize_with_one_copy(t) : summarize_in_place(t);
}

UpdateStats Learner::update(const replay::Batch& b) {
  online_->train();
  UpdateTensors t;
  if (graphed_) {
    t = graphed_->run(b);
  } else {
    optimizer_->zero_flat_grad();
    t = forward_backward(b);
  }
  // Checked before the optimizer step, so that a fault never reaches the weights.
  UpdateStats s = summarize_update(t, /*one_device_copy=*/device_.is_cuda());
  if (s.non_finite.empty()) optimizer_->step();
  return s;
}

int64_t Learner::graph_captures() const { return graphed_ ? graphed_->captures() : 0; }

void Learner::sync_target() { models::copy_parameters(*online_, *target_, cfg_.tau); }

}  // namespace mdqn::core
