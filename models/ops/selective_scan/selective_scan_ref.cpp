// Composed-op reference of the selective scan (mamba-ssm's selective_scan_ref). Shape legend: u, delta, z (b, d, l);
// A (d, n); B, C (b, n, l) or (b, g, n, l); D, delta_bias (d).
#include "models/ops/selective_scan/selective_scan_ref.h"

#include <vector>

namespace mdqn::ops {

namespace {
// (b, n, l) or (b, g, n, l) -> (b, d, l, n), repeating each group's slice over its d / g channels.
torch::Tensor per_channel(const torch::Tensor& X, int64_t dim) {
  torch::Tensor x = X.dim() == 3 ? X.unsqueeze(1) : X;
  x = x.repeat_interleave(dim / x.size(1), 1);
  return x.permute({0, 1, 3, 2});
}
}  // namespace

torch::Tensor selective_scan_ref(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                                 const torch::Tensor& B, const torch::Tensor& C,
                                 const c10::optional<torch::Tensor>& D, const c10::optional<torch::Tensor>& z,
                                 const c10::optional<torch::Tensor>& delta_bias, bool delta_softplus) {
  const int64_t dim = u.size(1), L = u.size(2);
  torch::Tensor dt = delta;
  if (delta_bias && delta_bias->defined()) dt = dt + delta_bias->unsqueeze(-1);
  if (delta_softplus) dt = torch::softplus(dt);  // beta 1, threshold 20: identity above 20
  const torch::Tensor deltaA = torch::exp(dt.unsqueeze(-1) * A.unsqueeze(1));  // (b, d, l, n)
  const torch::Tensor deltaB_u = (dt * u).unsqueeze(-1) * per_channel(B, dim);
  const torch::Tensor Cc = per_channel(C, dim);
  torch::Tensor h = torch::zeros({u.size(0), dim, A.size(1)}, u.options());
  std::vector<torch::Tensor> ys;
  ys.reserve(static_cast<size_t>(L));
  for (int64_t t = 0; t < L; ++t) {
    h = deltaA.select(2, t) * h + deltaB_u.select(2, t);
    ys.push_back((h * Cc.select(2, t)).sum(-1));
  }
  torch::Tensor y = torch::stack(ys, 2);
  if (D && D->defined()) y = y + u * D->unsqueeze(-1);
  if (z && z->defined()) y = y * torch::silu(*z);
  return y;
}

}  // namespace mdqn::ops
