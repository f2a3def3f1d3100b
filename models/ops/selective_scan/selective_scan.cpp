// ops::selective_scan: input validation, params filling, the device dispatch point and the
// autograd Function around the fused kernels (anchors §3.7).
#include "models/ops/selective_scan.h"

#include <torch/csrc/autograd/functions/utils.h>
#include <torch/csrc/autograd/saved_variable.h>

#include <sstream>
#include <string>
#include <vector>

#include "models/ops/selective_scan/selective_scan_cpu.h"
#include "models/ops/selective_scan/selective_scan_grad_pool.h"
#include "models/ops/selective_scan/selective_scan_params.h"
#include "models/ops/selective_scan/selective_scan_tensor_params.h"
#ifdef MDQN_HAS_CUDA_OPS
#include "models/ops/selective_scan/selective_scan_cuda.h"
#endif

namespace mdqn::ops {
namespace {

constexpr int64_t kMaxState = 256;

std::string shape_str(c10::IntArrayRef s) {
  std::ostringstream o;
  o << "(";
  for (size_t i = 0; i < s.size(); ++i) o << (i ? ", " : "") << s[i];
  o << (s.size() == 1 ? ",)" : ")");
  return o.str();
}

void check_shape(const char* name, const torch::Tensor& t, std::vector<int64_t> expected, const char* legend) {
  TORCH_CHECK(t.sizes() == c10::IntArrayRef(expected), "selective_scan: argument '", name, "' must have shape ", legend,
              " = ", shape_str(expected), ", got ", shape_str(t.sizes()));
}

void check_like_u(const char* name, const torch::Tensor& t, const torch::Tensor& u) {
  TORCH_CHECK(t.defined(), "selective_scan: argument '", name, "' is an undefined tensor");
  TORCH_CHECK(t.scalar_type() == u.scalar_type(), "selective_scan: argument '", name, "' must have u's dtype ",
              u.scalar_type(), ", got ", t.scalar_type());
  TORCH_CHECK(t.device() == u.device(), "selective_scan: argument '", name, "' must be on u's device ", u.device(),
              ", got ", t.device());
}

struct Dims {
  int64_t batch, dim, seqlen, dstate, ngroups;
};

// B or C: (Bsz, N, L) is one group; (Bsz, G, N, L) has G groups.
int64_t check_bc(const char* name, const torch::Tensor& X, const torch::Tensor& u, int64_t N) {
  check_like_u(name, X, u);
  const int64_t Bsz = u.size(0), L = u.size(2);
  TORCH_CHECK(X.dim() == 3 || X.dim() == 4, "selective_scan: argument '", name,
              "' must have shape (Bsz, N, L) = ", shape_str({Bsz, N, L}), " or (Bsz, G, N, L), got ",
              shape_str(X.sizes()));
  if (X.dim() == 3) {
    check_shape(name, X, {Bsz, N, L}, "(Bsz, N, L)");
    return 1;
  }
  const int64_t G = X.size(1);
  check_shape(name, X, {Bsz, G, N, L}, "(Bsz, G, N, L)");
  TORCH_CHECK(G >= 1 && u.size(1) % G == 0, "selective_scan: argument '", name, "' has G = ", G,
              " groups, expected a divisor of D = ", u.size(1));
  return G;
}

Dims validate(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A, const torch::Tensor& B,
              const torch::Tensor& C, const torch::Tensor& D, const torch::Tensor& z, const torch::Tensor& delta_bias) {
  TORCH_CHECK(u.defined(), "selective_scan: argument 'u' is an undefined tensor");
  TORCH_CHECK(u.scalar_type() == torch::kFloat32 || u.scalar_type() == torch::kFloat64,
              "selective_scan: argument 'u' must be float32 or float64, got ", u.scalar_type());
  TORCH_CHECK(u.dim() == 3, "selective_scan: argument 'u' must have shape (Bsz, D, L), got ", shape_str(u.sizes()));
  const int64_t Bsz = u.size(0), Dm = u.size(1), L = u.size(2);
  check_like_u("delta", delta, u);
  check_shape("delta", delta, {Bsz, Dm, L}, "(Bsz, D, L)");
  check_like_u("A", A, u);
  TORCH_CHECK(A.dim() == 2 && A.size(0) == Dm, "selective_scan: argument 'A' must have shape (D, N) with D = ", Dm,
              ", got ", shape_str(A.sizes()));
  const int64_t N = A.size(1);
  TORCH_CHECK(N >= 1 && N <= kMaxState, "selective_scan: argument 'A' has N = ", N,
              " states, expected 1 <= N <= ", kMaxState);
  const int64_t G = check_bc("B", B, u, N);
  const int64_t Gc = check_bc("C", C, u, N);
  TORCH_CHECK(G == Gc, "selective_scan: arguments 'B' and 'C' must have the same number of groups, got ", G, " and ",
              Gc);
  if (D.defined()) {
    check_like_u("D", D, u);
    check_shape("D", D, {Dm}, "(D)");
  }
  if (z.defined()) {
    check_like_u("z", z, u);
    check_shape("z", z, {Bsz, Dm, L}, "(Bsz, D, L)");
  }
  if (delta_bias.defined()) {
    check_like_u("delta_bias", delta_bias, u);
    check_shape("delta_bias", delta_bias, {Dm}, "(D)");
  }
  return {Bsz, Dm, L, N, G};
}

}  // namespace

namespace detail {

SelectiveScanParams tensor_params(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                                  const torch::Tensor& B, const torch::Tensor& C, const torch::Tensor& D,
                                  const torch::Tensor& z, const torch::Tensor& delta_bias, bool softplus) {
  SelectiveScanParams p;
  p.batch = u.size(0);
  p.dim = u.size(1);
  p.seqlen = u.size(2);
  p.dstate = A.size(1);
  p.ngroups = B.dim() == 4 ? B.size(1) : 1;
  p.dim_per_group = p.dim / p.ngroups;
  p.delta_softplus = softplus;
  p.u_ptr = u.data_ptr();
  p.u_batch_stride = u.stride(0), p.u_d_stride = u.stride(1), p.u_l_stride = u.stride(2);
  p.delta_ptr = delta.data_ptr();
  p.delta_batch_stride = delta.stride(0), p.delta_d_stride = delta.stride(1), p.delta_l_stride = delta.stride(2);
  p.A_ptr = A.data_ptr();
  p.A_d_stride = A.stride(0), p.A_n_stride = A.stride(1);
  // B and C as (Bsz, G, N, L), read from their strides: a (Bsz, N, L) tensor is one group (no
  // unsqueeze view: at RL sizes each view op is host time in every forward and backward).
  const int g = B.dim() == 4 ? 1 : 0;  // 1: a group dimension at index 1, before N and L
  p.B_ptr = B.data_ptr();
  p.B_batch_stride = B.stride(0), p.B_group_stride = g ? B.stride(1) : 0;
  p.B_n_stride = B.stride(1 + g), p.B_l_stride = B.stride(2 + g);
  p.C_ptr = C.data_ptr();
  p.C_batch_stride = C.stride(0), p.C_group_stride = g ? C.stride(1) : 0;
  p.C_n_stride = C.stride(1 + g), p.C_l_stride = C.stride(2 + g);
  if (D.defined()) p.D_ptr = D.data_ptr(), p.D_stride = D.stride(0);
  if (delta_bias.defined()) p.delta_bias_ptr = delta_bias.data_ptr(), p.delta_bias_stride = delta_bias.stride(0);
  if (z.defined()) {
    p.z_ptr = z.data_ptr();
    p.z_batch_stride = z.stride(0), p.z_d_stride = z.stride(1), p.z_l_stride = z.stride(2);
  }
  return p;
}

}  // namespace detail

namespace {

// The device dispatch point. CUDA inputs run the float32 kernels of selective_scan_cuda.h (built
// when MDQN_HAS_CUDA_OPS); validate() has already checked that every argument is on u's device.
#ifdef MDQN_HAS_CUDA_OPS
void check_cuda_dtype(const torch::Tensor& u) {
  TORCH_CHECK(u.scalar_type() == torch::kFloat32, "selective_scan: the CUDA kernels take float32, argument 'u' is ",
              u.scalar_type());
}
#endif

// What is left after the CUDA dispatch: the CPU kernels, or an error naming the device.
void check_cpu_device(const torch::Tensor& u) {
  TORCH_CHECK(u.device().is_cpu(), "selective_scan: no kernel for device ", u.device(),
              " in this build (the CUDA kernels need a build against a LibTorch with CUDA, MDQN_WITH_CUDA_OPS; "
              "README, Build); move the inputs to the CPU");
}

void run_fwd(const SelectiveScanParams& p, const torch::Tensor& u) {
#ifdef MDQN_HAS_CUDA_OPS
  if (u.is_cuda()) return check_cuda_dtype(u), cuda::selective_scan_fwd(p, u.get_device());
#endif
  check_cpu_device(u);
  if (u.scalar_type() == torch::kFloat64)
    cpu::selective_scan_fwd<double>(p);
  else
    cpu::selective_scan_fwd<float>(p);
}

void run_bwd(const SelectiveScanBwdParams& p, const torch::Tensor& u) {
#ifdef MDQN_HAS_CUDA_OPS
  if (u.is_cuda()) return check_cuda_dtype(u), cuda::selective_scan_bwd(p, u.get_device());
#endif
  check_cpu_device(u);
  if (u.scalar_type() == torch::kFloat64)
    cpu::selective_scan_bwd<double>(p);
  else
    cpu::selective_scan_bwd<float>(p);
}

torch::Tensor forward_impl(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                           const torch::Tensor& B, const torch::Tensor& C, const torch::Tensor& D,
                           const torch::Tensor& z, const torch::Tensor& delta_bias, bool softplus, bool last_only,
                           torch::Tensor* ypre = nullptr) {
  const Dims dims = validate(u, delta, A, B, C, D, z, delta_bias);
  // Like mamba-ssm, out takes delta's layout: in the block that is (Bsz, L, D) memory, so the
  // out_proj that follows reads it as a plain matrix with no transposed copy.
  const bool dense = delta.is_non_overlapping_and_dense();
  torch::Tensor out = last_only ? torch::empty({dims.batch, dims.dim}, u.options())
                      : dense   ? torch::empty_like(delta)
                                : torch::empty({dims.batch, dims.dim, dims.seqlen}, u.options());
  SelectiveScanParams p = detail::tensor_params(u, delta, A, B, C, D, z, delta_bias, softplus);
  p.last_only = last_only;
  p.out_ptr = out.data_ptr();
  p.out_batch_stride = out.stride(0), p.out_d_stride = out.stride(1);
  p.out_l_stride = last_only ? 0 : out.stride(2);
  // For a backward to come (ypre given): the pre-gate y, so the backward's recompute needs no
  // per-step output reductions. Only the CPU kernels use it, and only a gated full scan needs it.
  if (ypre && z.defined() && !last_only && u.device().is_cpu()) {
    *ypre = torch::empty({dims.batch, dims.dim, dims.seqlen}, u.options());
    p.ypre_ptr = ypre->data_ptr();
  }
  run_fwd(p, u);
  return out;
}

torch::Tensor value_or_undefined(const c10::optional<torch::Tensor>& t) { return t ? *t : torch::Tensor(); }

using torch::autograd::variable_list;

// The op's autograd node: a torch::autograd::Node holding its saved inputs and flags as members. A
// torch::autograd::Function costs more host time per step at RL sizes (it also keeps per-input
// metadata, a string-keyed map for the flags and copies of the saved tensors; docs/performance.md,
// host floor rows).
class SelectiveScanBackward : public torch::autograd::Node {
 public:
  enum Saved { kU, kDelta, kA, kB, kC, kD, kZ, kBias, kYpre, kSaved };
  std::string name() const override { return "mdqn::ops::SelectiveScanBackward"; }
  // After a backward without retain_graph: unpack() then reports autograd's "backward through the
  // graph a second time" error.
  void release_variables() override {
    for (auto& v : saved_) v.reset_data();
  }
  variable_list apply(variable_list&& grads) override;

  torch::autograd::SavedVariable saved_[kSaved];
  bool softplus_ = false, last_only_ = false;
};

torch::Tensor forward_with_node(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                                const torch::Tensor& B, const torch::Tensor& C, const torch::Tensor& D,
                                const torch::Tensor& z, const torch::Tensor& delta_bias, bool softplus,
                                bool last_only) {
  // The backward recomputes the states from the inputs; besides them it keeps only the pre-gate y
  // (CPU, gated full scans), one value per output.
  torch::Tensor ypre;
  torch::Tensor out;
  {
    const torch::NoGradGuard no_grad;
    out = forward_impl(u, delta, A, B, C, D, z, delta_bias, softplus, last_only, &ypre);
  }
  auto node = std::shared_ptr<SelectiveScanBackward>(new SelectiveScanBackward(), torch::autograd::deleteNode);
  node->set_next_edges(torch::autograd::collect_next_edges(u, delta, A, B, C, D, z, delta_bias));
  const torch::Tensor* in[] = {&u, &delta, &A, &B, &C, &D, &z, &delta_bias, &ypre};
  for (int i = 0; i < SelectiveScanBackward::kSaved; ++i)
    node->saved_[i] = torch::autograd::SavedVariable(*in[i], /*is_output=*/false);
  node->softplus_ = softplus, node->last_only_ = last_only;
  torch::autograd::set_history(out, node);
  return out;
}

variable_list SelectiveScanBackward::apply(variable_list&& grads) {
  // The fused kernels record no graph: a double backward (create_graph) through this op would get
  // constant gradients silently, so it is refused (as PyTorch's once_differentiable does).
  TORCH_CHECK(!torch::GradMode::is_enabled(),
              "selective_scan: double backward (create_graph=true) is not supported; its backward runs fused "
              "kernels that record no graph");
  torch::Tensor t[kSaved];
  for (int i = 0; i < kSaved; ++i) t[i] = saved_[i].unpack();
  const torch::Tensor &u = t[kU], &delta = t[kDelta], &A = t[kA], &B = t[kB], &C = t[kC], &D = t[kD], &z = t[kZ],
                      &delta_bias = t[kBias], &ypre = t[kYpre];
  const bool softplus = softplus_, last_only = last_only_;
  torch::Tensor dout = grads[0];
  if (!dout.defined()) dout = last_only ? torch::zeros({u.size(0), u.size(1)}, u.options()) : torch::zeros_like(u);
  // The forward validated these; autograd's version counters reject any changed in place since, and
  // the engine has checked dout against out's shape (a second validate() is host time per step).
  const Dims dims{u.size(0), u.size(1), u.size(2), A.size(1), B.dim() == 4 ? B.size(1) : 1};
  SelectiveScanBwdParams p;
  static_cast<SelectiveScanParams&>(p) = detail::tensor_params(u, delta, A, B, C, D, z, delta_bias, softplus);
  p.last_only = last_only;
  TORCH_INTERNAL_ASSERT(ypre.defined() || last_only || !z.defined() || u.is_cuda(),
                        "selective_scan: the CPU backward of a gated scan needs the forward's pre-gate y");
  if (ypre.defined()) p.ypre_ptr = ypre.data_ptr();
  p.dout_ptr = dout.data_ptr();
  p.dout_batch_stride = dout.stride(0), p.dout_d_stride = dout.stride(1);
  p.dout_l_stride = last_only ? 0 : dout.stride(2);
  const auto opts = u.options();
  // On the CPU du / ddelta / dz take their inputs' layout where channels are fastest (in the Mamba
  // block, (Bsz, L, D) memory), so the elementwise and GEMM backward steps after the scan read them
  // without strided loops or copies; those three are allocated on their own. Every other gradient,
  // and on CUDA (whose kernels write contiguous (Bsz, D, L)) all of them, comes from one GradPool.
  detail::GradPool pool;
  const auto channels_fastest = [&](const torch::Tensor& x) { return !u.is_cuda() && x.stride(1) < x.stride(2); };
  const auto add_bdl = [&](const torch::Tensor& x) {
    return !x.defined() || channels_fastest(x) ? -1 : pool.add({dims.batch, dims.dim, dims.seqlen});
  };
  const int iu = add_bdl(u), idelta = add_bdl(delta), iz = add_bdl(z);
  const int iA = pool.add({dims.dim, dims.dstate});
  // The kernels write dB and dC as contiguous (Bsz, G, N, L), which is also B's and C's own shape.
  const int iB = pool.add(B.sizes()), iC = pool.add(C.sizes());
  const int iD = D.defined() ? pool.add({dims.dim}) : -1, ibias = delta_bias.defined() ? pool.add({dims.dim}) : -1;
  pool.allocate(opts);
  const auto bdl = [&](const torch::Tensor& x, int i) {
    if (!x.defined()) return torch::Tensor();
    return i >= 0 ? pool.get(i) : torch::empty({dims.batch, dims.seqlen, dims.dim}, opts).transpose(1, 2);
  };
  torch::Tensor du = bdl(u, iu), ddelta = bdl(delta, idelta), dz = bdl(z, iz);
  torch::Tensor dA = pool.get(iA), dB = pool.get(iB), dC = pool.get(iC);
  torch::Tensor dD = iD >= 0 ? pool.get(iD) : torch::Tensor();
  torch::Tensor ddelta_bias = ibias >= 0 ? pool.get(ibias) : torch::Tensor();
  p.du_ptr = du.data_ptr(), p.ddelta_ptr = ddelta.data_ptr(), p.dA_ptr = dA.data_ptr();
  p.dB_ptr = dB.data_ptr(), p.dC_ptr = dC.data_ptr();
  if (dD.defined()) p.dD_ptr = dD.data_ptr();
  if (dz.defined()) {
    p.dz_ptr = dz.data_ptr();
    p.dz_batch_stride = dz.stride(0), p.dz_d_stride = dz.stride(1), p.dz_l_stride = dz.stride(2);
  }
  p.du_batch_stride = du.stride(0), p.du_d_stride = du.stride(1), p.du_l_stride = du.stride(2);
  p.ddelta_batch_stride = ddelta.stride(0), p.ddelta_d_stride = ddelta.stride(1);
  p.ddelta_l_stride = ddelta.stride(2);
  if (ddelta_bias.defined()) p.ddelta_bias_ptr = ddelta_bias.data_ptr();
  run_bwd(p, u);
  return {du, ddelta, dA, dB, dC, dD, dz, ddelta_bias};
}

}  // namespace

namespace {

torch::Tensor scan(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A, const torch::Tensor& B,
                   const torch::Tensor& C, const c10::optional<torch::Tensor>& D, const c10::optional<torch::Tensor>& z,
                   const c10::optional<torch::Tensor>& delta_bias, bool delta_softplus, bool last_only) {
  const torch::Tensor Dt = value_or_undefined(D), zt = value_or_undefined(z), bt = value_or_undefined(delta_bias);
  const bool needs_grad = torch::GradMode::is_enabled() &&
                          (u.requires_grad() || delta.requires_grad() || A.requires_grad() || B.requires_grad() ||
                           C.requires_grad() || (Dt.defined() && Dt.requires_grad()) ||
                           (zt.defined() && zt.requires_grad()) || (bt.defined() && bt.requires_grad()));
  // Acting and target-network passes skip the autograd node entirely.
  if (!needs_grad) return forward_impl(u, delta, A, B, C, Dt, zt, bt, delta_softplus, last_only);
  return forward_with_node(u, delta, A, B, C, Dt, zt, bt, delta_softplus, last_only);
}

}  // namespace

torch::Tensor selective_scan(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                             const torch::Tensor& B, const torch::Tensor& C, const c10::optional<torch::Tensor>& D,
                             const c10::optional<torch::Tensor>& z, const c10::optional<torch::Tensor>& delta_bias,
                             bool delta_softplus) {
  return scan(u, delta, A, B, C, D, z, delta_bias, delta_softplus, /*last_only=*/false);
}

torch::Tensor selective_scan_last(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                                  const torch::Tensor& B, const torch::Tensor& C, const c10::optional<torch::Tensor>& D,
                                  const c10::optional<torch::Tensor>& z, const c10::optional<torch::Tensor>& delta_bias,
                                  bool delta_softplus) {
  // Any other shape of u is reported by validate(); a last step needs L >= 1 on every device.
  TORCH_CHECK(!(u.defined() && u.dim() == 3 && u.size(2) == 0),
              "selective_scan_last: argument 'u' must have at least one time step (L >= 1), got shape ",
              shape_str(u.sizes()));
  // The CUDA kernels have no last-only mode: there the full scan runs and autograd selects.
  if (u.defined() && u.is_cuda())
    return scan(u, delta, A, B, C, D, z, delta_bias, delta_softplus, false).select(2, u.size(2) - 1);
  return scan(u, delta, A, B, C, D, z, delta_bias, delta_softplus, /*last_only=*/true);
}

std::vector<std::string> selective_scan_cuda_variant_notes() {
  std::vector<std::string> notes;
#ifdef MDQN_HAS_CUDA_OPS
  for (int v = 0; v < cuda::kChunkedFwdVariants; ++v) {
    const cuda::ChunkedVariantInfo i = cuda::chunked_variant_info(v);
    std::ostringstream o;
    o << "chunked variant " << v << ": " << i.channels_per_block << " channels x " << i.lanes_per_channel << " lanes x "
      << i.steps_per_lane << " steps, " << i.threads << " threads, " << i.registers << " registers, " << i.local_bytes
      << " B local (spills), " << i.static_shared_bytes << " B shared, " << i.blocks_per_sm
      << " blocks per SM = " << i.blocks_per_sm * i.channels_per_block << " channels per SM"
      << (v == cuda::kChunkedFwdVariant ? " (default)" : "");
    notes.push_back(o.str());
  }
#endif
  return notes;
}

}  // namespace mdqn::ops
