// Mamba-1 block forward (full sequence and single step) and mamba-ssm's initialisation (spec §2).
#include "models/mamba_block.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "models/ops/causal_conv1d.h"
#include "models/ops/selective_scan.h"

namespace mdqn::models {
namespace {

void require(bool ok, const std::string& what, int64_t got) {
  if (!ok) throw std::invalid_argument("MambaBlock: " + what + ", got " + std::to_string(got));
}

}  // namespace

RMSNormImpl::RMSNormImpl(int64_t dim, double eps) : eps_(eps) {
  weight_ = register_parameter("weight", torch::ones({dim}));
}

torch::Tensor RMSNormImpl::forward(const torch::Tensor& x) {
  return x * torch::rsqrt(x.pow(2).mean(-1, /*keepdim=*/true) + eps_) * weight_;
}

MambaBlockImpl::MambaBlockImpl(int64_t d_model, const MambaConfig& cfg)
    : d_model_(d_model), d_inner_(cfg.expand * d_model), d_state_(cfg.d_state), d_conv_(cfg.d_conv) {
  require(d_model >= 1, "d_model must be >= 1", d_model);
  require(cfg.expand >= 1, "mamba.expand must be >= 1", cfg.expand);
  require(cfg.d_state >= 1 && cfg.d_state <= 256, "mamba.d_state must be in 1..256", cfg.d_state);
  require(cfg.d_conv >= 1, "mamba.d_conv must be >= 1", cfg.d_conv);
  require(cfg.dt_rank >= 0, "mamba.dt_rank must be >= 0 (0 = ceil(d_model / 16))", cfg.dt_rank);
  if (!(cfg.dt_min > 0 && cfg.dt_max >= cfg.dt_min))
    throw std::invalid_argument("MambaBlock: expected 0 < mamba.dt_min <= mamba.dt_max, got dt_min " +
                                std::to_string(cfg.dt_min) + ", dt_max " + std::to_string(cfg.dt_max));
  dt_rank_ = cfg.dt_rank > 0 ? cfg.dt_rank : (d_model + 15) / 16;
  in_proj = register_module("in_proj", torch::nn::Linear(torch::nn::LinearOptions(d_model, 2 * d_inner_).bias(cfg.bias)));
  conv1d = register_module("conv1d", torch::nn::Conv1d(torch::nn::Conv1dOptions(d_inner_, d_inner_, d_conv_)
                                                           .groups(d_inner_)
                                                           .padding(d_conv_ - 1)
                                                           .bias(cfg.conv_bias)));
  x_proj = register_module("x_proj", torch::nn::Linear(torch::nn::LinearOptions(d_inner_, dt_rank_ + 2 * d_state_).bias(false)));
  dt_proj = register_module("dt_proj", torch::nn::Linear(dt_rank_, d_inner_));
  out_proj = register_module("out_proj", torch::nn::Linear(torch::nn::LinearOptions(d_inner_, d_model).bias(cfg.bias)));

  torch::NoGradGuard no_grad;
  // dt_proj: weight U(+-dt_rank^-1/2); bias = softplus^-1(dt) with dt log-uniform in [dt_min, dt_max),
  // so softplus(bias) starts in the configured range (mamba-ssm "random" dt init, dt_scale 1).
  const double s = 1.0 / std::sqrt(static_cast<double>(dt_rank_));
  dt_proj->weight.uniform_(-s, s);
  torch::Tensor dt = torch::exp(torch::rand({d_inner_}, torch::kFloat64) * (std::log(cfg.dt_max) - std::log(cfg.dt_min)) +
                                std::log(cfg.dt_min))
                         .clamp_min(cfg.dt_init_floor);
  dt_proj->bias.copy_(dt + torch::log(-torch::expm1(-dt)));
  // S4D-real: A = -(1..N) for every channel.
  A_log_ = register_parameter(
      "A_log", torch::log(torch::arange(1, d_state_ + 1, torch::kFloat32)).repeat({d_inner_, 1}).contiguous());
  D_ = register_parameter("D", torch::ones({d_inner_}));
}

namespace {

// y = x W[rows]^T (+ b[rows]) for a block of a Linear's output rows.
torch::Tensor linear_rows(const torch::Tensor& x, const torch::nn::Linear& lin, int64_t first, int64_t count) {
  const torch::Tensor b = lin->bias.defined() ? lin->bias.narrow(0, first, count) : torch::Tensor();
  return torch::linear(x, lin->weight.narrow(0, first, count), b);
}

}  // namespace

torch::Tensor MambaBlockImpl::forward(const torch::Tensor& x, bool last_only) {
  TORCH_CHECK(x.dim() == 3 && x.size(2) == d_model_, "MambaBlock: input must have shape (B, L, ", d_model_, "), got ",
              x.sizes());
  TORCH_CHECK(!last_only || x.size(1) >= 1, "MambaBlock: last_only needs at least one step, got ", x.sizes());
  const int64_t Bsz = x.size(0), L = x.size(1), Di = d_inner_, N = d_state_;
  // Everything stays in (B, L, channels) memory so each projection is one plain GEMM; the scan
  // reads (B, Di, L) views of it, since it takes any strides.
  torch::Tensor xs, z;  // (B, L, Di); (B, Di, L) view
  if (last_only) {
    // Only the last step's output is used, and the gate z and C enter the output only at that step
    // (the state needs u, dt and B at every step): z and C are projected for the last step alone
    // and broadcast over L with stride 0. The last-step scan never reads them at the other steps,
    // and their gradients there are exactly zero, so the expand's backward sum is exact.
    xs = linear_rows(x, in_proj, 0, Di);
    z = linear_rows(x.select(1, L - 1), in_proj, Di, Di).unsqueeze(2).expand({Bsz, Di, L});
  } else {
    // split, not two narrows: split's backward is one cat of the parts' gradients, where each narrow
    // would zero-fill a full-size gradient and autograd would then add the two.
    const std::vector<torch::Tensor> xz = in_proj->forward(x).split(Di, 2);
    xs = xz[0];
    z = xz[1].transpose(1, 2);
  }
  const torch::Tensor conv_w = conv1d->weight.view({Di, d_conv_});
  const c10::optional<torch::Tensor> conv_b =
      conv1d->bias.defined() ? c10::optional<torch::Tensor>(conv1d->bias) : c10::nullopt;
  const torch::Tensor u = torch::silu(ops::causal_conv1d(xs, conv_w, conv_b));  // (B, L, Di)
  torch::Tensor dt_in, Bm, Cm;  // (B*L, dt_rank); (B, N, L) views
  if (last_only) {
    const torch::Tensor dtb = linear_rows(u, x_proj, 0, dt_rank_ + N).view({Bsz * L, dt_rank_ + N});
    const std::vector<torch::Tensor> parts = dtb.split_with_sizes({dt_rank_, N}, 1);
    dt_in = parts[0];
    Bm = parts[1].view({Bsz, L, N}).transpose(1, 2);
    Cm = linear_rows(u.select(1, L - 1), x_proj, dt_rank_ + N, N).unsqueeze(2).expand({Bsz, N, L});
  } else {
    const std::vector<torch::Tensor> parts =
        x_proj->forward(u).view({Bsz * L, dt_rank_ + 2 * N}).split_with_sizes({dt_rank_, N, N}, 1);
    dt_in = parts[0];
    Bm = parts[1].view({Bsz, L, N}).transpose(1, 2);
    Cm = parts[2].view({Bsz, L, N}).transpose(1, 2);
  }
  // dt_proj's bias is added inside the scan (delta_bias), before the softplus.
  const torch::Tensor delta = torch::mm(dt_in, dt_proj->weight.t()).view({Bsz, L, Di}).transpose(1, 2);
  const torch::Tensor A = -torch::exp(A_log_);
  if (last_only) {  // the encoders' latent: the scan produces only the last step's output
    const torch::Tensor y_last = ops::selective_scan_last(u.transpose(1, 2), delta, A, Bm, Cm, D_, z, dt_proj->bias,
                                                          /*delta_softplus=*/true);  // (B, Di)
    return out_proj->forward(y_last).unsqueeze(1);
  }
  const torch::Tensor y = ops::selective_scan(u.transpose(1, 2), delta, A, Bm, Cm, D_, z, dt_proj->bias,
                                              /*delta_softplus=*/true);
  return out_proj->forward(y.transpose(1, 2));  // (B, L, Di), contiguous memory
}

MambaState MambaBlockImpl::initial_state(int64_t batch) const {
  const auto opts = A_log_.options();
  return {torch::zeros({batch, d_inner_, d_conv_}, opts), torch::zeros({batch, d_inner_, d_state_}, opts)};
}

torch::Tensor MambaBlockImpl::step(const torch::Tensor& x_t, MambaState& state) {
  TORCH_CHECK(x_t.dim() == 2 && x_t.size(1) == d_model_, "MambaBlock::step: input must have shape (B, ", d_model_,
              "), got ", x_t.sizes());
  const torch::Tensor xz = in_proj->forward(x_t);
  const torch::Tensor xs = xz.narrow(1, 0, d_inner_), z = xz.narrow(1, d_inner_, d_inner_);
  state.conv_state = torch::cat({state.conv_state.narrow(2, 1, d_conv_ - 1), xs.unsqueeze(2)}, 2);
  torch::Tensor xc = (state.conv_state * conv1d->weight.squeeze(1)).sum(-1);
  if (conv1d->bias.defined()) xc = xc + conv1d->bias;
  const torch::Tensor u = torch::silu(xc);  // (B, Di)
  const torch::Tensor x_dbl = x_proj->forward(u);
  const torch::Tensor dt = torch::softplus(dt_proj->forward(x_dbl.narrow(1, 0, dt_rank_)));  // (B, Di)
  const torch::Tensor Bt = x_dbl.narrow(1, dt_rank_, d_state_), Ct = x_dbl.narrow(1, dt_rank_ + d_state_, d_state_);
  const torch::Tensor dA = torch::exp(dt.unsqueeze(-1) * -torch::exp(A_log_));  // (B, Di, N)
  state.ssm_state = dA * state.ssm_state + (dt * u).unsqueeze(-1) * Bt.unsqueeze(1);
  torch::Tensor y = (state.ssm_state * Ct.unsqueeze(1)).sum(-1) + D_ * u;
  return out_proj->forward(y * torch::silu(z));
}

}  // namespace mdqn::models
