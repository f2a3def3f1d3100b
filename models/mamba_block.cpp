// Mamba-1 block forward (full sequence and single step) and mamba-ssm's initialisation, for P members.
#include "models/mamba_block.h"

#include "fields/field_check.h"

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

CausalConv1dImpl::CausalConv1dImpl(int64_t members, int64_t channels, int64_t kernel, bool with_bias) {
  weight = register_parameter("weight", torch::empty({members, channels, kernel}));
  if (with_bias) bias = register_parameter("bias", torch::empty({members, channels}));
  torch::NoGradGuard no_grad;
  const double bound = 1.0 / std::sqrt(static_cast<double>(kernel));  // fan_in = (C / groups) * K = K
  weight.uniform_(-bound, bound);
  if (with_bias) bias.uniform_(-bound, bound);
}

torch::Tensor CausalConv1dImpl::forward(const torch::Tensor& x) {
  return ops::causal_conv1d(x, weight, bias.defined() ? c10::optional<torch::Tensor>(bias) : c10::nullopt);
}

void MambaConfig::visit(fields::FieldVisitor& v) {
  v.field("d_state", d_state, fields::int_range(1, 256), "N, state size per channel (paper: 32 highway, 64 LunarLander)");
  v.field("d_conv", d_conv, fields::int_range(1, 64), "depthwise causal conv width");
  v.field("expand", expand, fields::int_range(1, 64), "d_inner = expand * d_model");
  v.field("dt_rank", dt_rank, fields::int_range(0, 65536), "rank of the dt projection (0 = ceil(d_model / 16))");
  v.field("dt_min", dt_min, fields::positive(), "dt init range lower bound");
  v.field("dt_max", dt_max, fields::positive(), "dt init range upper bound");
  v.field("dt_init_floor", dt_init_floor, fields::positive(), "floor of the initial dt");
  v.field("conv_bias", conv_bias, "bias of the causal conv");
  v.field("bias", bias, "bias of in_proj and out_proj");
  v.field("n_layers", n_layers, fields::int_range(1, 128), "Mamba blocks; > 1 adds pre-norm RMSNorm residuals");
  v.rule("dt_max", dt_max < dt_min ? "expected dt_max >= dt_min (" + std::to_string(dt_min) + "), got " + std::to_string(dt_max) : "");
}

MambaBlockImpl::MambaBlockImpl(int64_t d_model, const MambaConfig& cfg, int64_t members)
    : d_model_(d_model), d_inner_(cfg.expand * d_model), d_state_(cfg.d_state), d_conv_(cfg.d_conv), members_(members) {
  require(members >= 1, "members must be >= 1", members);
  require(d_model >= 1, "d_model must be >= 1", d_model);
  fields::check_fields(cfg, "model.mamba");
  dt_rank_ = cfg.dt_rank > 0 ? cfg.dt_rank : (d_model + 15) / 16;
  const int64_t P = members;
  in_proj = register_module("in_proj", PopLinear(P, d_model, 2 * d_inner_, cfg.bias));
  conv1d = register_module("conv1d", CausalConv1d(P, d_inner_, d_conv_, cfg.conv_bias));
  x_proj = register_module("x_proj", PopLinear(P, d_inner_, dt_rank_ + 2 * d_state_, /*bias=*/false));
  dt_proj = register_module("dt_proj", PopLinear(P, dt_rank_, d_inner_));
  out_proj = register_module("out_proj", PopLinear(P, d_inner_, d_model, cfg.bias));

  torch::NoGradGuard no_grad;
  // dt_proj: weight U(+-dt_rank^-1/2); bias = softplus^-1(dt) with dt log-uniform in [dt_min, dt_max),
  // so softplus(bias) starts in the configured range (mamba-ssm "random" dt init, dt_scale 1).
  const double s = 1.0 / std::sqrt(static_cast<double>(dt_rank_));
  dt_proj->weight.uniform_(-s, s);
  torch::Tensor dt = torch::exp(torch::rand({P, d_inner_}, torch::kFloat64) * (std::log(cfg.dt_max) - std::log(cfg.dt_min)) +
                                std::log(cfg.dt_min))
                         .clamp_min(cfg.dt_init_floor);
  dt_proj->bias.copy_(dt + torch::log(-torch::expm1(-dt)));
  // S4D-real: A = -(1..N) for every channel.
  A_log_ = register_parameter(
      "A_log", torch::log(torch::arange(1, d_state_ + 1, torch::kFloat32)).repeat({P, d_inner_, 1}).contiguous());
  D_ = register_parameter("D", torch::ones({P, d_inner_}));
}

torch::Tensor MambaBlockImpl::forward(const torch::Tensor& x, bool last_only) {
  if (members_ == 1 && x.dim() == 3) return forward(x.unsqueeze(0), last_only).squeeze(0);  // (B, L, d_model)
  TORCH_CHECK(x.dim() == 4 && x.size(0) == members_ && x.size(3) == d_model_, "MambaBlock: input must have shape (P = ",
              members_, ", B, L, ", d_model_, "), got ", x.sizes());
  TORCH_CHECK(!last_only || x.size(2) >= 1, "MambaBlock: last_only needs at least one step, got ", x.sizes());
  const int64_t P = members_, Bsz = x.size(1), L = x.size(2), Di = d_inner_, N = d_state_, R = dt_rank_;
  // Everything stays in (P, B, L, channels) memory so each projection is one batched GEMM; the scan
  // reads (P, B, channels, L) views of it, since it takes any strides.
  torch::Tensor xs, z;  // (P, B, L, Di); (P, B, Di, L) view
  if (last_only) {
    // Only the last step's output is used, and the gate z and C enter the output only at that step
    // (the state needs u, dt and B at every step): z and C are projected for the last step alone
    // and broadcast over L with stride 0. The last-step scan never reads them at the other steps,
    // and their gradients there are exactly zero, so the expand's backward sum is exact.
    xs = in_proj->forward_rows(x, 0, Di);
    z = in_proj->forward_rows(x.select(2, L - 1), Di, Di).unsqueeze(3).expand({P, Bsz, Di, L});
  } else {
    // split, not two narrows: split's backward is one cat of the parts' gradients, where each narrow
    // would zero-fill a full-size gradient and autograd would then add the two.
    const std::vector<torch::Tensor> xz = in_proj->forward(x).split(Di, 3);
    xs = xz[0];
    z = xz[1].transpose(2, 3);
  }
  const torch::Tensor u = torch::silu(conv1d->forward(xs));  // (P, B, L, Di)
  torch::Tensor dt_in, Bm, Cm;  // (P, B*L, R); (P, B, N, L) views
  if (last_only) {
    const std::vector<torch::Tensor> parts = x_proj->forward_rows(u, 0, R + N).split_with_sizes({R, N}, 3);
    dt_in = parts[0].reshape({P, Bsz * L, R});
    Bm = parts[1].transpose(2, 3);
    Cm = x_proj->forward_rows(u.select(2, L - 1), R + N, N).unsqueeze(3).expand({P, Bsz, N, L});
  } else {
    const std::vector<torch::Tensor> parts = x_proj->forward(u).split_with_sizes({R, N, N}, 3);
    dt_in = parts[0].reshape({P, Bsz * L, R});
    Bm = parts[1].transpose(2, 3);
    Cm = parts[2].transpose(2, 3);
  }
  // dt_proj's bias is added inside the scan (delta_bias), before the softplus.
  const torch::Tensor delta = torch::bmm(dt_in, dt_proj->weight.transpose(1, 2)).view({P, Bsz, L, Di}).transpose(2, 3);
  const torch::Tensor A = -torch::exp(A_log_);
  if (last_only) {  // the encoders' latent: the scan produces only the last step's output
    const torch::Tensor y_last = ops::selective_scan_population_last(u.transpose(2, 3), delta, A, Bm, Cm, D_, z,
                                                                     dt_proj->bias, /*delta_softplus=*/true);
    return out_proj->forward(y_last).unsqueeze(2);  // (P, B, 1, d_model)
  }
  const torch::Tensor y = ops::selective_scan_population(u.transpose(2, 3), delta, A, Bm, Cm, D_, z, dt_proj->bias,
                                                         /*delta_softplus=*/true);
  return out_proj->forward(y.transpose(2, 3));  // (P, B, L, Di): delta's memory layout
}

MambaState MambaBlockImpl::initial_state(int64_t batch) const {
  const auto opts = A_log_.options();
  return {torch::zeros({members_, batch, d_inner_, d_conv_}, opts),
          torch::zeros({members_, batch, d_inner_, d_state_}, opts)};
}

torch::Tensor MambaBlockImpl::step(const torch::Tensor& x_t, MambaState& state) {
  if (members_ == 1 && x_t.dim() == 2) return step(x_t.unsqueeze(0), state).squeeze(0);  // (B, d_model)
  TORCH_CHECK(x_t.dim() == 3 && x_t.size(0) == members_ && x_t.size(2) == d_model_,
              "MambaBlock::step: input must have shape (P = ", members_, ", B, ", d_model_, "), got ", x_t.sizes());
  const torch::Tensor xz = in_proj->forward(x_t);
  const torch::Tensor xs = xz.narrow(2, 0, d_inner_), z = xz.narrow(2, d_inner_, d_inner_);
  state.conv_state = torch::cat({state.conv_state.narrow(3, 1, d_conv_ - 1), xs.unsqueeze(3)}, 3);
  torch::Tensor xc = (state.conv_state * conv1d->weight.unsqueeze(1)).sum(-1);
  if (conv1d->bias.defined()) xc = xc + conv1d->bias.unsqueeze(1);
  const torch::Tensor u = torch::silu(xc);  // (P, B, Di)
  const torch::Tensor x_dbl = x_proj->forward(u);
  const torch::Tensor dt = torch::softplus(dt_proj->forward(x_dbl.narrow(2, 0, dt_rank_)));  // (P, B, Di)
  const torch::Tensor Bt = x_dbl.narrow(2, dt_rank_, d_state_), Ct = x_dbl.narrow(2, dt_rank_ + d_state_, d_state_);
  const torch::Tensor dA = torch::exp(dt.unsqueeze(-1) * -torch::exp(A_log_).unsqueeze(1));  // (P, B, Di, N)
  state.ssm_state = dA * state.ssm_state + (dt * u).unsqueeze(-1) * Bt.unsqueeze(2);
  torch::Tensor y = (state.ssm_state * Ct.unsqueeze(2)).sum(-1) + D_.unsqueeze(1) * u;
  return out_proj->forward(y * torch::silu(z));
}

}  // namespace mdqn::models
