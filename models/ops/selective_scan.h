#pragma once
// The selective scan of Mamba-1 (mamba-ssm's selective_scan_fn), differentiable, CPU float32/float64.
// On CUDA float32 too when built with the CUDA kernels; docs/models.md describes the kernels.
#include <torch/torch.h>

namespace mdqn::ops {

/// y = selective_scan(u, delta, A, B, C, D, z, delta_bias, delta_softplus), per (b, d, t):
///   dt = delta + delta_bias (softplus'd when delta_softplus, identity above 20)
///   h_t = exp(dt A) * h_{t-1} + dt B_t u_t,  h_{-1} = 0;   y_t = <C_t, h_t> + D u_t;  y *= SiLU(z)
/// Shapes: u, delta, z (Bsz, D, L); A (D, N) with 1 <= N <= 256; B, C (Bsz, N, L) or (Bsz, G, N, L)
/// with D % G == 0 (channel d uses group d / (D/G)); D, delta_bias (D). Every tensor must share
/// u's dtype (float32 or float64) and device; any strides are accepted. Returns y (Bsz, D, L),
/// contiguous. Gradients flow to every tensor input through a hand-written, deterministic backward
/// (autograd node mdqn::ops::SelectiveScanBackward). That backward is not itself differentiable: a
/// double backward through it (create_graph=true) throws instead of returning constant gradients.
/// Bad input throws c10::Error naming the argument with the expected and actual shape / dtype.
torch::Tensor selective_scan(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                             const torch::Tensor& B, const torch::Tensor& C,
                             const c10::optional<torch::Tensor>& D, const c10::optional<torch::Tensor>& z,
                             const c10::optional<torch::Tensor>& delta_bias, bool delta_softplus);

/// The last time step of selective_scan with the same arguments: y[:, :, L-1] as (Bsz, D), bit for
/// bit the same values, differentiable. For callers that read only the last step (the encoders'
/// latent): on the CPU the kernels then skip every other step's output reduction, gating and, in
/// the backward, dy terms. On CUDA it is the full scan's last column.
torch::Tensor selective_scan_last(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                                  const torch::Tensor& B, const torch::Tensor& C,
                                  const c10::optional<torch::Tensor>& D, const c10::optional<torch::Tensor>& z,
                                  const c10::optional<torch::Tensor>& delta_bias, bool delta_softplus);

/// P independent selective scans in one call, one per population member (P runs trained in
/// lockstep), each with its own A, B, C, D and delta_bias: u, delta, z (P, Bsz, D, L); A (P, D, N);
/// B, C (P, Bsz, N, L); D, delta_bias (P, D). Any strides. Returns y (P, Bsz, D, L); member p's
/// slice is selective_scan of member p's slices, bit for bit on the CPU. Same semantics, dtype and
/// device rules, autograd node and errors as selective_scan (errors name the population shapes).
/// On the CPU the kernels read the members in place (a Mamba block's permuted (P, Bsz, L, D)
/// views are not copied); A, D and delta_bias are copied when a member's rows do not follow the
/// previous member's (they are small). On CUDA it is detail::selective_scan_population_composed.
torch::Tensor selective_scan_population(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                                        const torch::Tensor& B, const torch::Tensor& C,
                                        const c10::optional<torch::Tensor>& D, const c10::optional<torch::Tensor>& z,
                                        const c10::optional<torch::Tensor>& delta_bias, bool delta_softplus);

/// The last time step of selective_scan_population: y[:, :, :, L-1] as (P, Bsz, D), bit for bit,
/// differentiable; on the CPU it skips the other steps' outputs as selective_scan_last does.
torch::Tensor selective_scan_population_last(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                                             const torch::Tensor& B, const torch::Tensor& C,
                                             const c10::optional<torch::Tensor>& D,
                                             const c10::optional<torch::Tensor>& z,
                                             const c10::optional<torch::Tensor>& delta_bias, bool delta_softplus);

namespace detail {

/// The population form through the classic op, for devices whose kernels take only the classic
/// layout (CUDA): one scan of P*D channels in P B/C groups, u, delta and z regrouped to
/// (Bsz, P*D, L) (copies when P > 1), the result viewed back as (P, Bsz, D, L) or, with last_only,
/// (P, Bsz, D). Inputs as selective_scan_population's, already validated. Runs on any device the
/// classic op runs on (the tests check it on the CPU).
torch::Tensor selective_scan_population_composed(const torch::Tensor& u, const torch::Tensor& delta,
                                                 const torch::Tensor& A, const torch::Tensor& B, const torch::Tensor& C,
                                                 const c10::optional<torch::Tensor>& D,
                                                 const c10::optional<torch::Tensor>& z,
                                                 const c10::optional<torch::Tensor>& delta_bias, bool delta_softplus,
                                                 bool last_only);

}  // namespace detail

}  // namespace mdqn::ops
