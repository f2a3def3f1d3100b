#include "core/learner.h"

#include <torch/version.h>

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace mdqn::core {

namespace {
// A population network's parameters are views of the member-major flat buffer (flat_optimizer.h),
// not dense for P > 1, and autograd's accumulation into their gradient views then prints, once per
// process, that they do not obey its "gradient layout contract" and "may impair performance". The
// accumulation is in place and as fast as for dense views; this handler drops that one message and
// passes every other warning on.
class LayoutContractFilter : public c10::WarningHandler {
 public:
  explicit LayoutContractFilter(c10::WarningHandler* next) : next_(next) {}
#if TORCH_VERSION_MAJOR >= 2
  void process(const c10::Warning& w) override {
    if (!is_layout_contract(w.msg())) next_->process(w);
  }
#else
  void process(const c10::SourceLocation& where, const std::string& msg, bool verbatim) override {
    if (!is_layout_contract(msg)) next_->process(where, msg, verbatim);
  }
#endif

 private:
  static bool is_layout_contract(const std::string& msg) {
    return msg.find("do not obey the gradient layout contract") != std::string::npos;
  }
  c10::WarningHandler* next_;
};

void filter_layout_contract_warning() {
#if TORCH_VERSION_MAJOR >= 2
  namespace handlers = c10::WarningUtils;
#else
  namespace handlers = c10::Warning;
#endif
  static LayoutContractFilter filter(handlers::get_warning_handler());
  static const bool installed = (handlers::set_warning_handler(&filter), true);
  (void)installed;
}

std::unique_ptr<FlatAdam> make_optimizer(const AgentConfig& c, models::QNetwork& net) {
  FlatAdamOptions o;
  o.lr = c.lr;
  o.eps = c.adam_eps;
  o.amsgrad = c.amsgrad;
  o.decoupled_weight_decay = c.optimizer == "adamw";
  o.weight_decay = o.decoupled_weight_decay ? c.weight_decay : 0.0;  // Adam here is weight-decay free
  return std::make_unique<FlatAdam>(net->parameters(), o, net->members());
}
}  // namespace

Learner::Learner(const AgentConfig& cfg, models::QNetwork online, models::QNetwork target, torch::Device device,
                 bool cuda_graph)
    : Learner(cfg, std::vector<double>{cfg.grad_clip}, std::move(online), std::move(target), device, cuda_graph) {}

Learner::Learner(const AgentConfig& cfg, std::vector<double> grad_clips, models::QNetwork online,
                 models::QNetwork target, torch::Device device, bool cuda_graph)
    : cfg_(cfg), grad_clips_(std::move(grad_clips)), online_(std::move(online)), target_(std::move(target)), device_(device) {
  const int64_t P = online_->members();
  if (target_->members() != P || static_cast<int64_t>(grad_clips_.size()) != P)
    throw std::invalid_argument("Learner: the online network has " + std::to_string(P) + " members, the target " +
                                std::to_string(target_->members()) + ", and " + std::to_string(grad_clips_.size()) +
                                " grad_clip values were given");
  target_->eval();
  for (auto& p : target_->parameters()) p.set_requires_grad(false);
  if (P > 1) filter_layout_contract_warning();
  optimizer_ = make_optimizer(cfg_, online_);
  clip_limits_ = optimizer_->clip_limits(grad_clips_);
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
  torch::Tensor q_all = online_->forward(b.obs);  // (P, B, A)
  UpdateTensors t;
  t.q = q_all.gather(2, b.actions.unsqueeze(2)).squeeze(2);
  {
    torch::NoGradGuard no_grad;
    torch::Tensor next_q;
    if (cfg_.double_dqn) {
      torch::Tensor best = online_->forward(b.next_obs).argmax(2, /*keepdim=*/true);
      next_q = target_->forward(b.next_obs).gather(2, best).squeeze(2);
    } else {
      next_q = std::get<0>(target_->forward(b.next_obs).max(2));
    }
    t.target = b.rewards + b.bootstrap * next_q;
  }
  t.td = t.q - t.target;
  torch::Tensor per_sample = torch::huber_loss(t.q, t.target, at::Reduction::None, cfg_.huber_delta);
  t.loss = (b.weights * per_sample).mean(1);  // (P): each member's own batch mean
  // Members share no parameter, so the sum's gradient is every member's own gradient.
  t.loss.sum().backward();
  // Per-member global norms over the flat gradient buffer; clipped where grad_clip > 0. On the
  // device, so that the host syncs once below (and a CUDA graph can hold the whole step).
  t.grad_norm = optimizer_->clip_grad_norms_on_device(clip_limits_);
  return t;
}

namespace {
const char* const kCheckedNames[] = {"Q-values", "TD targets", "TD loss"};

// The checks of one member that need only scalars: the first non-finite of the three flags (1 = all
// finite), then the norm and the priorities.
void finish_checks(UpdateStats& s, const double flags[3]) {
  for (int i = 0; i < 3 && s.non_finite.empty(); ++i)
    if (flags[i] == 0.0) s.non_finite = kCheckedNames[i];
  if (s.non_finite.empty() && !std::isfinite(s.grad_norm)) s.non_finite = "gradient norm";
  for (double p : s.abs_td)
    if (s.non_finite.empty() && !std::isfinite(p)) s.non_finite = "priorities";
}

bool all_finite(const float* p, int64_t n) {
  for (int64_t i = 0; i < n; ++i)
    if (!std::isfinite(p[i])) return false;
  return true;
}

std::vector<UpdateStats> summarize_with_one_copy(const UpdateTensors& t) {
  // One host copy for every number the host needs: per member the finite checks, the norm, the
  // loss, mean Q, then |td| per sample (each separate copy would be a device sync).
  const int64_t P = t.q.size(0), B = t.q.size(1);
  const torch::Tensor q = t.q.detach();
  const torch::Tensor per_member =
      torch::stack({torch::isfinite(q).all(1), torch::isfinite(t.target).all(1), torch::isfinite(t.loss.detach())})
          .to(torch::kFloat64);
  const torch::Tensor numbers = torch::stack({t.grad_norm, t.loss.detach(), q.mean(1)}).to(torch::kFloat64);
  const torch::Tensor summary =
      torch::cat({per_member.view({-1}), numbers.view({-1}), t.td.detach().abs().to(torch::kFloat64).view({-1})})
          .to(torch::kCPU);
  const double* v = summary.data_ptr<double>();
  std::vector<UpdateStats> out(static_cast<size_t>(P));
  for (int64_t m = 0; m < P; ++m) {
    UpdateStats& s = out[static_cast<size_t>(m)];
    const double* nums = v + 3 * P;
    s.grad_norm = nums[m], s.loss = nums[P + m], s.mean_q = nums[2 * P + m];
    const double* td = v + 6 * P + m * B;
    s.abs_td.assign(td, td + B);
    const double flags[3] = {v[m], v[P + m], v[2 * P + m]};
    finish_checks(s, flags);
  }
  return out;
}

std::vector<UpdateStats> summarize_in_place(const UpdateTensors& t) {
  // On the CPU the tensors are already host memory: read them where they are, without the dozen
  // small ops that gathering them into one copy takes. The same numbers, bit for bit (a test).
  const int64_t P = t.q.size(0), B = t.q.size(1);
  const torch::Tensor q = t.q.detach().contiguous(), target = t.target.detach().contiguous();
  const torch::Tensor td = t.td.detach().contiguous(), loss = t.loss.detach().to(torch::kFloat64).contiguous();
  const torch::Tensor norm = t.grad_norm.to(torch::kFloat64).contiguous();
  const torch::Tensor mean_q = q.mean(1).to(torch::kFloat64).contiguous();
  std::vector<UpdateStats> out(static_cast<size_t>(P));
  for (int64_t m = 0; m < P; ++m) {
    UpdateStats& s = out[static_cast<size_t>(m)];
    s.grad_norm = norm.data_ptr<double>()[m], s.loss = loss.data_ptr<double>()[m];
    s.mean_q = mean_q.data_ptr<double>()[m];
    const double flags[3] = {all_finite(q.data_ptr<float>() + m * B, B) ? 1.0 : 0.0,
                             all_finite(target.data_ptr<float>() + m * B, B) ? 1.0 : 0.0,
                             std::isfinite(s.loss) ? 1.0 : 0.0};
    const float* p = td.data_ptr<float>() + m * B;
    s.abs_td.resize(static_cast<size_t>(B));
    for (int64_t i = 0; i < B; ++i) s.abs_td[static_cast<size_t>(i)] = std::abs(static_cast<double>(p[i]));
    finish_checks(s, flags);
  }
  return out;
}
}  // namespace

std::vector<UpdateStats> summarize_update(const UpdateTensors& t, bool one_device_copy) {
  return one_device_copy ? summarize_with_one_copy(t) : summarize_in_place(t);
}

std::vector<UpdateStats> Learner::update(const replay::Batch& b) {
  online_->train();
  UpdateTensors t;
  if (graphed_) {
    t = graphed_->run(b);
  } else {
    optimizer_->zero_flat_grad();
    t = forward_backward(b);
  }
  // Checked before the optimizer step: a fault that every member shares never reaches the weights.
  std::vector<UpdateStats> s = summarize_update(t, /*one_device_copy=*/device_.is_cuda());
  bool any_finite = false;
  for (const UpdateStats& m : s) any_finite = any_finite || m.non_finite.empty();
  if (any_finite) optimizer_->step();
  return s;
}

int64_t Learner::graph_captures() const { return graphed_ ? graphed_->captures() : 0; }

void Learner::sync_target() { models::copy_parameters(*online_, *target_, cfg_.tau); }

}  // namespace mdqn::core
