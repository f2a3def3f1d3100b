// Channels-last depthwise causal conv1d: CPU forward / backward kernels and the autograd Function.
// Legend: x, out, dout (P, B, L, C); weight (P, C, K); bias (P, C), one weight and bias per
// population member p. The single-run form x (B, L, C), weight (C, K), bias (C) is P = 1. Loops run
// over c innermost, unit stride.
#include "models/ops/causal_conv1d.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <memory>

namespace mdqn::ops {
namespace {

// Sizes and element strides of x as (P, B, L, C), read from a 3-D x as P = 1 without a view op.
struct Dims {
  int64_t P, B, L, C, K;
  int64_t xp, xb, xl;  // member, batch and time strides of x (channel stride 1)
};

Dims dims_of(const torch::Tensor& x, int64_t K) {
  const int64_t o = x.dim() - 3;  // 1 with a member axis
  return {o ? x.size(0) : 1,   x.size(o),   x.size(o + 1),  x.size(o + 2), K,
          o ? x.stride(0) : 0, x.stride(o), x.stride(o + 1)};
}

// wT is (P, K, C) contiguous, bias (P, C) contiguous or null; out is (P, B, L, C) contiguous.
template <typename T>
void conv_fwd(const Dims& d, const T* xp, const T* w, const T* bias, T* op) {
  const int64_t B = d.B, L = d.L, C = d.C, K = d.K;
  at::parallel_for(0, d.P * B, 1, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r) {
      const int64_t m = r / B, b = r % B;
      const T* xr = xp + m * d.xp + b * d.xb;
      const T* wm = w + m * K * C;
      const T* bm = bias ? bias + m * C : nullptr;
      for (int64_t t = 0; t < L; ++t) {
        T* __restrict o = op + (r * L + t) * C;
        for (int64_t c = 0; c < C; ++c) o[c] = bm ? bm[c] : T(0);
        for (int64_t k = 0; k < K; ++k) {
          const int64_t s = t - (K - 1) + k;
          if (s < 0) continue;
          const T* __restrict xs = xr + s * d.xl;
          const T* __restrict wk = wm + k * C;
          for (int64_t c = 0; c < C; ++c) o[c] += wk[c] * xs[c];
        }
      }
    }
  });
}

// One (member, batch) row of the backward: its dx, and its partial sums of dw (K, C) and db (C).
template <typename T>
void conv_bwd_row(const Dims& d, const T* xr, const T* wm, const T* gr, T* dxr, T* __restrict dwr, T* __restrict dbr) {
  const int64_t L = d.L, C = d.C, K = d.K;
  std::fill(dwr, dwr + K * C, T(0));
  std::fill(dbr, dbr + C, T(0));
  for (int64_t t = 0; t < L; ++t) {
    T* __restrict dx = dxr + t * C;
    for (int64_t c = 0; c < C; ++c) dx[c] = T(0);
    // x[s] feeds outputs t = s + (K - 1) - k for k = 0..K-1.
    for (int64_t k = 0; k < K; ++k) {
      const int64_t to = t + (K - 1) - k;
      if (to >= L) continue;
      const T* __restrict go = gr + to * C;
      const T* __restrict wk = wm + k * C;
      for (int64_t c = 0; c < C; ++c) dx[c] += wk[c] * go[c];
    }
    const T* __restrict gt = gr + t * C;
    for (int64_t c = 0; c < C; ++c) dbr[c] += gt[c];
    for (int64_t k = 0; k < K; ++k) {
      const int64_t s = t - (K - 1) + k;
      if (s < 0) continue;
      const T* __restrict xs = xr + s * d.xl;
      T* __restrict dwk = dwr + k * C;
      for (int64_t c = 0; c < C; ++c) dwk[c] += gt[c] * xs[c];
    }
  }
}

// g (dout) and dx are (P, B, L, C) contiguous; dwT (P, K, C) and db (P, C) contiguous.
template <typename T>
void conv_bwd(const Dims& d, const T* xp, const T* w, const T* g, T* dxp, T* dw, T* db) {
  const int64_t B = d.B, L = d.L, C = d.C, KC = d.K * d.C, rows = d.P * B;
  // Per-(member, batch) partial sums of dw and db, each zeroed by its own row task (in parallel, while
  // in cache) and reduced over its member's batch rows in a fixed order below (no atomics).
  const std::unique_ptr<T[]> pw(new T[rows * KC]), pb(new T[rows * C]);
  at::parallel_for(0, rows, 1, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r) {
      const int64_t m = r / B, b = r % B;
      conv_bwd_row(d, xp + m * d.xp + b * d.xb, w + m * KC, g + r * L * C, dxp + r * L * C, pw.get() + r * KC,
                   pb.get() + r * C);
    }
  });
  at::parallel_for(0, d.P, 1, [&](int64_t m0, int64_t m1) {
    for (int64_t m = m0; m < m1; ++m) {
      T* __restrict dwm = dw + m * KC;
      T* __restrict dbm = db + m * C;
      std::fill(dwm, dwm + KC, T(0));
      std::fill(dbm, dbm + C, T(0));
      for (int64_t r = m * B; r < (m + 1) * B; ++r) {
        const T* __restrict pwr = pw.get() + r * KC;
        const T* __restrict pbr = pb.get() + r * C;
        for (int64_t i = 0; i < KC; ++i) dwm[i] += pwr[i];
        for (int64_t c = 0; c < C; ++c) dbm[c] += pbr[c];
      }
    }
  });
}

// Channel stride 1 is what the kernels index; other layouts are copied once.
torch::Tensor channels_unit(const torch::Tensor& x) { return x.stride(-1) == 1 ? x : x.contiguous(); }

// Shapes of both forms: x (B, L, C), weight (C, K), bias (C); or x (P, B, L, C), weight (P, C, K),
// bias (P, C).
void check_shapes(const torch::Tensor& x, const torch::Tensor& weight, const c10::optional<torch::Tensor>& bias) {
  TORCH_CHECK(x.dim() == 3 || x.dim() == 4,
              "causal_conv1d: argument 'x' must have shape (B, L, C) or (P, B, L, C), got ", x.sizes());
  const int64_t C = x.size(-1);
  if (x.dim() == 3) {
    TORCH_CHECK(weight.dim() == 2 && weight.size(0) == C && weight.size(1) >= 1,
                "causal_conv1d: argument 'weight' must have shape (C, K) with C = ", C, ", got ", weight.sizes());
    TORCH_CHECK(!bias || (bias->dim() == 1 && bias->size(0) == C), "causal_conv1d: argument 'bias' must have shape (",
                C, ",), got ", bias->sizes());
    return;
  }
  const int64_t P = x.size(0);
  TORCH_CHECK(weight.dim() == 3 && weight.size(0) == P && weight.size(1) == C && weight.size(2) >= 1,
              "causal_conv1d: argument 'weight' must have shape (P, C, K) with P = ", P, ", C = ", C, ", got ",
              weight.sizes());
  TORCH_CHECK(!bias || (bias->dim() == 2 && bias->size(0) == P && bias->size(1) == C),
              "causal_conv1d: argument 'bias' must have shape (P, C) = (", P, ", ", C, "), got ", bias->sizes());
}

void check_inputs(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias) {
  check_shapes(x, weight, bias.defined() ? c10::optional<torch::Tensor>(bias) : c10::nullopt);
  TORCH_CHECK(x.scalar_type() == torch::kFloat32 || x.scalar_type() == torch::kFloat64,
              "causal_conv1d: argument 'x' must be float32 or float64, got ", x.scalar_type());
  TORCH_CHECK(x.device().is_cpu(), "causal_conv1d: only CPU tensors are supported, got 'x' on ", x.device());
  TORCH_CHECK(weight.scalar_type() == x.scalar_type() && weight.device() == x.device(),
              "causal_conv1d: argument 'weight' must match x's dtype and device");
  if (bias.defined())
    TORCH_CHECK(bias.scalar_type() == x.scalar_type() && bias.device() == x.device(),
                "causal_conv1d: argument 'bias' must have x's dtype/device, got ", bias.scalar_type(), " on ",
                bias.device());
}

// weight (C, K) or (P, C, K) as the kernels' (K, C) or (P, K, C), contiguous.
torch::Tensor weight_kc(const torch::Tensor& weight) { return weight.transpose(-2, -1).contiguous(); }

template <typename T>
const T* ptr_or_null(const torch::Tensor& t) {
  return t.defined() ? t.data_ptr<T>() : nullptr;
}

torch::Tensor forward_impl(const torch::Tensor& x_in, const torch::Tensor& weight, const torch::Tensor& bias) {
  check_inputs(x_in, weight, bias);
  const torch::Tensor x = channels_unit(x_in);
  const torch::Tensor wT = weight_kc(weight);
  const torch::Tensor b = bias.defined() ? bias.contiguous() : bias;
  torch::Tensor out = torch::empty(x.sizes(), x.options());
  const Dims d = dims_of(x, weight.size(-1));
  if (x.scalar_type() == torch::kFloat64)
    conv_fwd<double>(d, x.data_ptr<double>(), wT.data_ptr<double>(), ptr_or_null<double>(b), out.data_ptr<double>());
  else
    conv_fwd<float>(d, x.data_ptr<float>(), wT.data_ptr<float>(), ptr_or_null<float>(b), out.data_ptr<float>());
  return out;
}

using torch::autograd::AutogradContext;
using torch::autograd::variable_list;

class CausalConv1dFunction : public torch::autograd::Function<CausalConv1dFunction> {
 public:
  static torch::Tensor forward(AutogradContext* ctx, const torch::Tensor& x, const torch::Tensor& weight,
                               const c10::optional<torch::Tensor>& bias) {
    const torch::Tensor b = bias ? *bias : torch::Tensor();
    ctx->save_for_backward({x, weight});
    ctx->saved_data["has_bias"] = b.defined();
    return forward_impl(x, weight, b);
  }

  static variable_list backward(AutogradContext* ctx, variable_list grad_outputs) {
    const variable_list s = ctx->get_saved_variables();
    const torch::Tensor x = channels_unit(s[0]), wT = weight_kc(s[1]);
    const torch::Tensor g = grad_outputs[0].contiguous();
    torch::Tensor dx = torch::empty(x.sizes(), x.options());
    // db is bias-shaped: weight's sizes without K.
    torch::Tensor dwT = torch::empty_like(wT), db = torch::empty(s[1].sizes().slice(0, s[1].dim() - 1), x.options());
    const Dims d = dims_of(x, s[1].size(-1));
    if (x.scalar_type() == torch::kFloat64)
      conv_bwd<double>(d, x.data_ptr<double>(), wT.data_ptr<double>(), g.data_ptr<double>(), dx.data_ptr<double>(),
                       dwT.data_ptr<double>(), db.data_ptr<double>());
    else
      conv_bwd<float>(d, x.data_ptr<float>(), wT.data_ptr<float>(), g.data_ptr<float>(), dx.data_ptr<float>(),
                      dwT.data_ptr<float>(), db.data_ptr<float>());
    return {dx, dwT.transpose(-2, -1).contiguous(), ctx->saved_data["has_bias"].toBool() ? db : torch::Tensor()};
  }
};

}  // namespace

// Non-CPU devices (CUDA) use this: K shifted multiply-adds (K is small, 4), differentiated by autograd.
// With a member axis, member p's weight and bias broadcast over its (B, L) as (P, 1, 1, C).
torch::Tensor causal_conv1d_composed(const torch::Tensor& x, const torch::Tensor& weight,
                                     const c10::optional<torch::Tensor>& bias) {
  check_shapes(x, weight, bias);
  TORCH_CHECK(weight.device() == x.device() && (!bias || bias->device() == x.device()),
              "causal_conv1d: arguments 'x', 'weight' and 'bias' must be on one device, got x on ", x.device(),
              " and weight on ", weight.device());
  const bool members = x.dim() == 4;
  const auto per_channel = [&](const torch::Tensor& t) { return members ? t.unsqueeze(1).unsqueeze(1) : t; };
  const int64_t L = x.size(-2), K = weight.size(-1), l_dim = x.dim() - 2;
  const torch::Tensor xp = torch::constant_pad_nd(x, {0, 0, K - 1, 0});
  torch::Tensor y = xp.narrow(l_dim, 0, L) * per_channel(weight.select(-1, 0));
  for (int64_t k = 1; k < K; ++k) y = y + xp.narrow(l_dim, k, L) * per_channel(weight.select(-1, k));
  return bias ? y + per_channel(*bias) : y;
}

torch::Tensor causal_conv1d(const torch::Tensor& x, const torch::Tensor& weight,
                            const c10::optional<torch::Tensor>& bias) {
  if (!x.device().is_cpu()) return causal_conv1d_composed(x, weight, bias);
  const bool needs_grad =
      torch::GradMode::is_enabled() && (x.requires_grad() || weight.requires_grad() || (bias && bias->requires_grad()));
  if (!needs_grad) return forward_impl(x, weight, bias ? *bias : torch::Tensor());
  return CausalConv1dFunction::apply(x, weight, bias);
}

}  // namespace mdqn::ops
