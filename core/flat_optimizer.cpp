#include "core/flat_optimizer.h"

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

namespace mdqn::core {

namespace {
std::unique_ptr<torch::optim::OptimizerOptions> base_options(const FlatAdamOptions& o) {
  // Only lr is read through the base class (get_lr / set_lr); the step uses FlatAdamOptions.
  auto d = std::make_unique<torch::optim::AdamWOptions>(o.lr);
  d->betas({o.beta1, o.beta2}).eps(o.eps).weight_decay(o.weight_decay).amsgrad(o.amsgrad);
  return d;
}

// Frozen parameters stay out of the buffer: torch's optimizers never touch a tensor without a gradient.
std::vector<torch::Tensor> trainable(std::vector<torch::Tensor> params) {
  std::vector<torch::Tensor> out;
  for (auto& p : params)
    if (p.requires_grad()) out.push_back(std::move(p));
  return out;
}
}  // namespace

FlatAdam::FlatAdam(std::vector<torch::Tensor> params, const FlatAdamOptions& options, int64_t members)
    : Optimizer(trainable(params), base_options(options)),
      opt_(options),
      members_(members),
      params_(trainable(std::move(params))) {
  if (params_.empty()) throw std::invalid_argument("FlatAdam: no parameters to optimize");
  if (members < 1) throw std::invalid_argument("FlatAdam: members must be >= 1, got " + std::to_string(members));
  const auto dtype = params_[0].scalar_type();
  const auto device = params_[0].device();
  int64_t per_member = 0;
  for (size_t i = 0; i < params_.size(); ++i) {
    const torch::Tensor& p = params_[i];
    if (p.scalar_type() != dtype || p.device() != device)
      throw std::invalid_argument("FlatAdam: parameter " + std::to_string(i) +
                                  " differs in dtype or device from parameter 0");
    if (members > 1 && (p.dim() < 1 || p.size(0) != members))
      throw std::invalid_argument("FlatAdam: parameter " + std::to_string(i) + " has no leading member axis of size " +
                                  std::to_string(members));
    offsets_.push_back(per_member);
    per_member += p.numel() / members;
  }
  const auto topts = params_[0].options().requires_grad(false);
  const int64_t total = members * per_member;
  flat_param_ = torch::empty({total}, topts);
  flat_grad_ = torch::zeros({total}, topts);
  exp_avg_ = torch::zeros({total}, topts);
  exp_avg_sq_ = torch::zeros({total}, topts);
  if (opt_.amsgrad) max_exp_avg_sq_ = torch::zeros({total}, topts);
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < params_.size(); ++i) {
    torch::Tensor& p = params_[i];
    const int64_t n = p.numel() / members;
    torch::Tensor view = rows(flat_param_).narrow(1, offsets_[i], n).view(p.sizes());
    view.copy_(p);
    p.set_data(view);
    p.mutable_grad() = rows(flat_grad_).narrow(1, offsets_[i], n).view(p.sizes());
  }
}

void FlatAdam::rebind() {
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < params_.size(); ++i) {
    torch::Tensor& p = params_[i];
    const int64_t n = p.numel() / members_;
    const auto* want_p = static_cast<const char*>(flat_param_.data_ptr()) + offsets_[i] * flat_param_.element_size();
    if (p.data_ptr() != want_p) {
      torch::Tensor view = rows(flat_param_).narrow(1, offsets_[i], n).view(p.sizes());
      view.copy_(p);
      p.set_data(view);
    }
    const auto* want_g = static_cast<const char*>(flat_grad_.data_ptr()) + offsets_[i] * flat_grad_.element_size();
    const torch::Tensor& g = p.grad();
    if (!g.defined() || g.data_ptr() != want_g) {
      torch::Tensor view = rows(flat_grad_).narrow(1, offsets_[i], n).view(p.sizes());
      if (g.defined()) view.copy_(g);
      else view.zero_();
      p.mutable_grad() = view;
    }
  }
}

void FlatAdam::zero_flat_grad() {
  rebind();
  flat_grad_.zero_();
}

torch::Tensor FlatAdam::member_norms() { return rows(flat_grad_).norm(2, {1}); }

double FlatAdam::clip_grad_norm(double max_norm) {
  if (members_ != 1) throw std::logic_error("FlatAdam::clip_grad_norm: " + std::to_string(members_) + " members");
  rebind();
  torch::NoGradGuard no_grad;
  const double total = member_norms().item<double>();
  if (max_norm > 0) {
    const double coef = max_norm / (total + 1e-6);
    if (coef < 1.0) flat_grad_.mul_(coef);
  }
  return total;
}

torch::Tensor FlatAdam::clip_limits(const std::vector<double>& grad_clips) const {
  if (static_cast<int64_t>(grad_clips.size()) != members_)
    throw std::invalid_argument("FlatAdam::clip_limits: " + std::to_string(grad_clips.size()) + " clips for " +
                                std::to_string(members_) + " members");
  std::vector<double> limits;
  for (double c : grad_clips) limits.push_back(c > 0 ? c : std::numeric_limits<double>::infinity());
  return torch::tensor(limits, torch::kFloat64).to(flat_grad_.device());
}

torch::Tensor FlatAdam::clip_grad_norms_on_device(const torch::Tensor& max_norms) {
  rebind();
  torch::NoGradGuard no_grad;
  const torch::Tensor norms = member_norms();
  // In float64 as clip_grad_norm's host arithmetic, then rounded to the gradients' dtype as its
  // scalar multiply does; an unclipped member gets exactly 1.
  const torch::Tensor coef = (max_norms / (norms.to(torch::kFloat64) + 1e-6)).clamp_max_(1.0);
  rows(flat_grad_).mul_(coef.to(flat_grad_.scalar_type()).unsqueeze(1));
  return norms;
}

torch::Tensor FlatAdam::clip_grad_norm_on_device(double max_norm) {
  if (members_ != 1) throw std::logic_error("FlatAdam::clip_grad_norm_on_device: " + std::to_string(members_) + " members");
  return clip_grad_norms_on_device(clip_limits({max_norm})).squeeze(0);
}

torch::Tensor FlatAdam::step(LossClosure closure) {
  torch::Tensor loss;
  if (closure) {
    torch::AutoGradMode enable(true);
    loss = closure();
  }
  rebind();
  torch::NoGradGuard no_grad;
  // torch::optim::AdamW / Adam's element-wise formulas, in their order.
  const double lr = param_groups_[0].options().get_lr();
  torch::Tensor grad = flat_grad_;
  if (opt_.weight_decay != 0) {
    if (opt_.decoupled_weight_decay) flat_param_.mul_(1 - lr * opt_.weight_decay);
    else grad = grad.add(flat_param_, opt_.weight_decay);
  }
  ++step_;
  const double bc1 = 1 - std::pow(opt_.beta1, static_cast<double>(step_));
  const double bc2 = 1 - std::pow(opt_.beta2, static_cast<double>(step_));
  exp_avg_.mul_(opt_.beta1).add_(grad, 1 - opt_.beta1);
  exp_avg_sq_.mul_(opt_.beta2).addcmul_(grad, grad, 1 - opt_.beta2);
  torch::Tensor denom;
  if (opt_.amsgrad) {
    torch::max_out(max_exp_avg_sq_, exp_avg_sq_, max_exp_avg_sq_);
    denom = (max_exp_avg_sq_.sqrt() / std::sqrt(bc2)).add_(opt_.eps);
  } else {
    denom = (exp_avg_sq_.sqrt() / std::sqrt(bc2)).add_(opt_.eps);
  }
  flat_param_.addcdiv_(exp_avg_, denom, -lr / bc1);
  return loss;
}

void FlatAdam::save(torch::serialize::OutputArchive& archive) const {
  if (members_ != 1) throw std::logic_error("FlatAdam::save: use save_member for " + std::to_string(members_) + " members");
  save_member(archive, 0);
}

void FlatAdam::save_member(torch::serialize::OutputArchive& archive, int64_t member) const {
  if (member < 0 || member >= members_)
    throw std::invalid_argument("FlatAdam::save_member: member " + std::to_string(member) + " of " +
                                std::to_string(members_));
  archive.write("flat_adam.step", torch::tensor(step_, torch::kInt64));
  archive.write("flat_adam.exp_avg", rows(exp_avg_)[member].clone(), /*is_buffer=*/true);
  archive.write("flat_adam.exp_avg_sq", rows(exp_avg_sq_)[member].clone(), /*is_buffer=*/true);
  if (opt_.amsgrad) archive.write("flat_adam.max_exp_avg_sq", rows(max_exp_avg_sq_)[member].clone(), /*is_buffer=*/true);
}

void FlatAdam::load_member(torch::serialize::InputArchive& archive, int64_t member) {
  if (member < 0 || member >= members_)
    throw std::invalid_argument("FlatAdam::load_member: member " + std::to_string(member) + " of " +
                                std::to_string(members_));
  torch::Tensor step, m, v, vmax;
  read_state(archive, step, m, v, vmax);
  torch::NoGradGuard no_grad;
  rows(exp_avg_)[member].copy_(m.view({-1}));
  rows(exp_avg_sq_)[member].copy_(v.view({-1}));
  if (opt_.amsgrad) rows(max_exp_avg_sq_)[member].copy_(vmax.view({-1}));
  step_ = step.item<int64_t>();  // the members of a population step together: each file holds the same count
  rebind();  // the network was loaded just before and has new storage
}

void FlatAdam::read_state(torch::serialize::InputArchive& archive, torch::Tensor& step, torch::Tensor& m,
                          torch::Tensor& v, torch::Tensor& vmax) const {
  try {
    archive.read("flat_adam.step", step);
    archive.read("flat_adam.exp_avg", m, /*is_buffer=*/true);
    archive.read("flat_adam.exp_avg_sq", v, /*is_buffer=*/true);
    if (opt_.amsgrad) archive.read("flat_adam.max_exp_avg_sq", vmax, /*is_buffer=*/true);
  } catch (const c10::Error& e) {
    throw std::runtime_error(
        "optimizer state: not written by mdqn's flat Adam/AdamW (an older mdqn, or amsgrad switched "
        "on since): " + std::string(e.what_without_backtrace()));
  }
  if (m.numel() != numel() || v.numel() != numel())
    throw std::runtime_error("optimizer state: " + std::to_string(m.numel()) + " moments for a network of " +
                             std::to_string(numel()) + " parameters (a checkpoint of another network?)");
}

void FlatAdam::load(torch::serialize::InputArchive& archive) {
  if (members_ != 1) throw std::logic_error("FlatAdam::load: use load_member for " + std::to_string(members_) + " members");
  load_member(archive, 0);
}

}  // namespace mdqn::core
