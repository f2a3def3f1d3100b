#pragma once
// The selective scan of Mamba-1 (mamba-ssm's selective_scan_fn), differentiable, CPU float32/float64.
// Contract: shared/design/architecture.md §3.1; semantics: shared/specs/mamba-selective-scan.md §3.
#include <torch/torch.h>

#include <string>
#include <vector>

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

/// One line per compiled mapping of the CUDA chunked forward (channels per block, registers, spills,
/// resident blocks per SM on the current device), for benchmark reports; empty in a build without
/// the CUDA kernels.
std::vector<std::string> selective_scan_cuda_variant_notes();

}  // namespace mdqn::ops
