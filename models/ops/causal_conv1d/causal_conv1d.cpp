// Channels-last depthwise causal conv1d: CPU forward / backward kernels and the autograd Function.
// Legend: x, out, dout (B, L, C); weight (C, K); bias (C). Loops run over c innermost, unit stride.
#include "models/ops/causal_conv1d.h"

#include <ATen/Parallel.h>

#include <vector>

namespace mdqn::ops {
namespace {

template <typename T>
void conv_fwd(const torch::Tensor& x, const torch::Tensor& wT, const T* bias, torch::Tensor& out) {
  const int64_t B = x.size(0), L = x.size(1), C = x.size(2), K = wT.size(0);
  const int64_t xb = x.stride(0), xl = x.stride(1);
  const T* xp = x.data_ptr<T>();
  const T* w = wT.data_ptr<T>();  // (K, C) contiguous
  T* op = out.data_ptr<T>();
  at::parallel_for(0, B, 1, [&](int64_t b0, int64_t b1) {
    for (int64_t b = b0; b < b1; ++b)
      for (int64_t t = 0; t < L; ++t) {
        T* __restrict o = op + (b * L + t) * C;
        for (int64_t c = 0; c < C; ++c) o[c] = bias ? bias[c] : T(0);
        for (int64_t k = 0; k < K; ++k) {
          const int64_t s = t - (K - 1) + k;
          if (s < 0) continue;
          const T* __restrict xs = xp + b * xb + s * xl;
          const T* __restrict wk = w + k * C;
          for (int64_t c = 0; c < C; ++c) o[c] += wk[c] * xs[c];
        }
      }
  });
}

template <typename T>
void conv_bwd(const torch::Tensor& x, const torch::Tensor& wT, const torch::Tensor& dout, torch::Tensor& dx,
              torch::Tensor& dwT, torch::Tensor& db) {
  const int64_t B = x.size(0), L = x.size(1), C = x.size(2), K = wT.size(0);
  const int64_t xb = x.stride(0), xl = x.stride(1);
  const T* xp = x.data_ptr<T>();
  const T* w = wT.data_ptr<T>();
  const T* g = dout.data_ptr<T>();  // contiguous
  T* dxp = dx.data_ptr<T>();
  // Per-batch partial sums of dw and db, reduced over b in a fixed order below (no atomics).
  std::vector<T> pw(static_cast<size_t>(B * K * C), T(0)), pb(static_cast<size_t>(B * C), T(0));
  at::parallel_for(0, B, 1, [&](int64_t b0, int64_t b1) {
    for (int64_t b = b0; b < b1; ++b) {
      T* __restrict dwb = pw.data() + b * K * C;
      T* __restrict dbb = pb.data() + b * C;
      for (int64_t t = 0; t < L; ++t) {
        T* __restrict d = dxp + (b * L + t) * C;
        for (int64_t c = 0; c < C; ++c) d[c] = T(0);
        // x[s] feeds outputs t = s + (K - 1) - k for k = 0..K-1.
        for (int64_t k = 0; k < K; ++k) {
          const int64_t to = t + (K - 1) - k;
          if (to >= L) continue;
          const T* __restrict go = g + (b * L + to) * C;
          const T* __restrict wk = w + k * C;
          for (int64_t c = 0; c < C; ++c) d[c] += wk[c] * go[c];
        }
        const T* __restrict gt = g + (b * L + t) * C;
        for (int64_t c = 0; c < C; ++c) dbb[c] += gt[c];
        for (int64_t k = 0; k < K; ++k) {
          const int64_t s = t - (K - 1) + k;
          if (s < 0) continue;
          const T* __restrict xs = xp + b * xb + s * xl;
          T* __restrict dwk = dwb + k * C;
          for (int64_t c = 0; c < C; ++c) dwk[c] += gt[c] * xs[c];
        }
      }
    }
  });
  T* dw = dwT.data_ptr<T>();
  T* dbp = db.data_ptr<T>();
  for (int64_t i = 0; i < K * C; ++i) dw[i] = T(0);
  for (int64_t c = 0; c < C; ++c) dbp[c] = T(0);
  for (int64_t b = 0; b < B; ++b) {
    for (int64_t i = 0; i < K * C; ++i) dw[i] += pw[b * K * C + i];
    for (int64_t c = 0; c < C; ++c) dbp[c] += pb[b * C + c];
  }
}

// Channel stride 1 is what the kernels index; other layouts are copied once.
torch::Tensor channels_unit(const torch::Tensor& x) { return x.stride(2) == 1 ? x : x.contiguous(); }

void check_inputs(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias) {
  TORCH_CHECK(x.dim() == 3, "causal_conv1d: argument 'x' must have shape (B, L, C), got ", x.sizes());
  TORCH_CHECK(x.scalar_type() == torch::kFloat32 || x.scalar_type() == torch::kFloat64,
              "causal_conv1d: argument 'x' must be float32 or float64, got ", x.scalar_type());
  TORCH_CHECK(x.device().is_cpu(), "causal_conv1d: only CPU tensors are supported, got 'x' on ", x.device());
  TORCH_CHECK(weight.dim() == 2 && weight.size(0) == x.size(2) && weight.size(1) >= 1,
              "causal_conv1d: argument 'weight' must have shape (C, K) with C = ", x.size(2), ", got ", weight.sizes());
  TORCH_CHECK(weight.scalar_type() == x.scalar_type() && weight.device() == x.device(),
              "causal_conv1d: argument 'weight' must match x's dtype and device");
  if (bias.defined())
    TORCH_CHECK(bias.dim() == 1 && bias.size(0) == x.size(2) && bias.scalar_type() == x.scalar_type() &&
                    bias.device() == x.device(),
                "causal_conv1d: argument 'bias' must have shape (", x.size(2), ",) and x's dtype/device, got ",
                bias.sizes(), " ", bias.scalar_type());
}

torch::Tensor forward_impl(const torch::Tensor& x_in, const torch::Tensor& weight, const torch::Tensor& bias) {
  check_inputs(x_in, weight, bias);
  const torch::Tensor x = channels_unit(x_in);
  const torch::Tensor wT = weight.t().contiguous();
  const torch::Tensor b = bias.defined() ? bias.contiguous() : bias;
  torch::Tensor out = torch::empty({x.size(0), x.size(1), x.size(2)}, x.options());
  if (x.scalar_type() == torch::kFloat64)
    conv_fwd<double>(x, wT, b.defined() ? b.data_ptr<double>() : nullptr, out);
  else
    conv_fwd<float>(x, wT, b.defined() ? b.data_ptr<float>() : nullptr, out);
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
    const torch::Tensor x = channels_unit(s[0]), wT = s[1].t().contiguous();
    const torch::Tensor g = grad_outputs[0].contiguous();
    torch::Tensor dx = torch::empty({x.size(0), x.size(1), x.size(2)}, x.options());
    torch::Tensor dwT = torch::empty_like(wT), db = torch::empty({x.size(2)}, x.options());
    if (x.scalar_type() == torch::kFloat64)
      conv_bwd<double>(x, wT, g, dx, dwT, db);
    else
      conv_bwd<float>(x, wT, g, dx, dwT, db);
    return {dx, dwT.t().contiguous(), ctx->saved_data["has_bias"].toBool() ? db : torch::Tensor()};
  }
};

}  // namespace

// Non-CPU devices (CUDA) use this: K shifted multiply-adds (K is small, 4), differentiated by autograd.
torch::Tensor causal_conv1d_composed(const torch::Tensor& x, const torch::Tensor& weight,
                                     const c10::optional<torch::Tensor>& bias) {
  TORCH_CHECK(x.dim() == 3, "causal_conv1d: argument 'x' must have shape (B, L, C), got ", x.sizes());
  TORCH_CHECK(weight.dim() == 2 && weight.size(0) == x.size(2) && weight.size(1) >= 1,
              "causal_conv1d: argument 'weight' must have shape (C, K) with C = ", x.size(2), ", got ", weight.sizes());
  TORCH_CHECK(weight.device() == x.device() && (!bias || bias->device() == x.device()),
              "causal_conv1d: arguments 'x', 'weight' and 'bias' must be on one device, got x on ", x.device(),
              " and weight on ", weight.device());
  const int64_t L = x.size(1), K = weight.size(1);
  const torch::Tensor xp = torch::constant_pad_nd(x, {0, 0, K - 1, 0});
  torch::Tensor y = xp.narrow(1, 0, L) * weight.select(1, 0);
  for (int64_t k = 1; k < K; ++k) y = y + xp.narrow(1, k, L) * weight.select(1, k);
  return bias ? y + *bias : y;
}

torch::Tensor causal_conv1d(const torch::Tensor& x, const torch::Tensor& weight, const c10::optional<torch::Tensor>& bias) {
  if (!x.device().is_cpu()) return causal_conv1d_composed(x, weight, bias);
  const bool needs_grad = torch::GradMode::is_enabled() &&
                          (x.requires_grad() || weight.requires_grad() || (bias && bias->requires_grad()));
  if (!needs_grad) return forward_impl(x, weight, bias ? *bias : torch::Tensor());
  return CausalConv1dFunction::apply(x, weight, bias);
}

}  // namespace mdqn::ops
