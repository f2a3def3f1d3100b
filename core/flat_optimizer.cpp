#include "core/flat_optimizer.h"

#include <cmath>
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

FlatAdam::FlatAdam(std::vector<torch::Tensor> params, const FlatAdamOptions& options)
    : Optimizer(trainable(params), base_options(options)), opt_(options), params_(trainable(std::move(params))) {
  if (params_.empty()) throw std::invalid_argument("FlatAdam: no parameters to optimize");
  const auto dtype = params_[0].scalar_type();
  const auto device = params_[0].device();
  int64_t total = 0;
  for (size_t i = 0; i < params_.size(); ++i) {
    const torch::Tensor& p = params_[i];
    if (p.scalar_type() != dtype || p.device() != device)
      throw std::invalid_argument("FlatAdam: parameter " + std::to_string(i) +
                                  " differs in dtype or device from parameter 0");
    offsets_.push_back(total);
    total += p.numel();
  }
  const auto topts = params_[0].options().requires_grad(false);
  flat_param_ = torch::empty({total}, topts);
  flat_grad_ = torch::zeros({total}, topts);
  exp_avg_ = torch::zeros({total}, topts);
  exp_avg_sq_ = torch::zeros({total}, topts);
  if (opt_.amsgrad) max_exp_avg_sq_ = torch::zeros({total}, topts);
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < params_.size(); ++i) {
    torch::Tensor& p = params_[i];
    torch::Tensor view = flat_param_.narrow(0, offsets_[i], p.numel()).view(p.sizes());
    view.copy_(p);
    p.set_data(view);
    p.mutable_grad() = flat_grad_.narrow(0, offsets_[i], p.numel()).view(p.sizes());
  }
}

void FlatAdam::rebind() {
  torch::NoGradGuard no_grad;
  for (size_t i = 0; i < params_.size(); ++i) {
    torch::Tensor& p = params_[i];
    const int64_t n = p.numel();
    const auto* want_p = static_cast<const char*>(flat_param_.data_ptr()) + offsets_[i] * flat_param_.element_size();
    if (p.data_ptr() != want_p) {
      torch::Tensor view = flat_param_.narrow(0, offsets_[i], n).view(p.sizes());
      view.copy_(p);
      p.set_data(view);
    }
    const auto* want_g = static_cast<const char*>(flat_grad_.data_ptr()) + offsets_[i] * flat_grad_.element_size();
    const torch::Tensor& g = p.grad();
    if (!g.defined() || g.data_ptr() != want_g) {
      torch::Tensor view = flat_grad_.narrow(0, offsets_[i], n).view(p.sizes());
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

double FlatAdam::clip_grad_norm(double max_norm) {
  rebind();
  torch::NoGradGuard no_grad;
  const torch::Tensor norm = flat_grad_.norm(2);
  const double total = norm.item<double>();
  if (max_norm > 0) {
    const double coef = max_norm / (total + 1e-6);
    if (coef < 1.0) flat_grad_.mul_(coef);
  }
  return total;
}

torch::Tensor FlatAdam::clip_grad_norm_on_device(double max_norm) {
  rebind();
  torch::NoGradGuard no_grad;
  const torch::Tensor norm = flat_grad_.norm(2);
  if (max_norm > 0) flat_grad_.mul_((max_norm / (norm.to(torch::kFloat64) + 1e-6)).clamp_max_(1.0));
  return norm;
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
  archive.write("flat_adam.step", torch::tensor(step_, torch::kInt64));
  archive.write("flat_adam.exp_avg", exp_avg_, /*is_buffer=*/true);
  archive.write("flat_adam.exp_avg_sq", exp_avg_sq_, /*is_buffer=*/true);
  if (opt_.amsgrad) archive.write("flat_adam.max_exp_avg_sq", max_exp_avg_sq_, /*is_buffer=*/true);
}

void FlatAdam::load(torch::serialize::InputArchive& archive) {
  torch::Tensor step, m, v, vmax;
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
  torch::NoGradGuard no_grad;
  exp_avg_.copy_(m.view({-1}));
  exp_avg_sq_.copy_(v.view({-1}));
  if (opt_.amsgrad) max_exp_avg_sq_.copy_(vmax.view({-1}));
  step_ = step.item<int64_t>();
  rebind();  // the network was loaded just before and has new storage
}

}  // namespace mdqn::core
