// ops::selective_scan: input validation, params filling, the device dispatch point and the
// autograd Function around the fused kernels.
#include "models/ops/selective_scan.h"

#include <torch/csrc/autograd/functions/utils.h>
#include <torch/csrc/autograd/saved_variable.h>

#include <sstream>
#include <string>
#include <utility>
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

void check_shape(const char* op, const char* name, const torch::Tensor& t, std::vector<int64_t> expected,
                 const char* legend) {
  TORCH_CHECK(t.sizes() == c10::IntArrayRef(expected), op, ": argument '", name, "' must have shape ", legend, " = ",
              shape_str(expected), ", got ", shape_str(t.sizes()));
}

void check_like_u(const char* op, const char* name, const torch::Tensor& t, const torch::Tensor& u) {
  TORCH_CHECK(t.defined(), op, ": argument '", name, "' is an undefined tensor");
  TORCH_CHECK(t.scalar_type() == u.scalar_type(), op, ": argument '", name, "' must have u's dtype ", u.scalar_type(),
              ", got ", t.scalar_type());
  TORCH_CHECK(t.device() == u.device(), op, ": argument '", name, "' must be on u's device ", u.device(), ", got ",
              t.device());
}

// An input with u's dtype and device and this shape; an optional one may also be absent.
void check_input(const char* op, const char* name, const torch::Tensor& t, const torch::Tensor& u,
                 std::vector<int64_t> expected, const char* legend) {
  check_like_u(op, name, t, u);
  check_shape(op, name, t, std::move(expected), legend);
}
void check_optional(const char* op, const char* name, const torch::Tensor& t, const torch::Tensor& u,
                    std::vector<int64_t> expected, const char* legend) {
  if (t.defined()) check_input(op, name, t, u, std::move(expected), legend);
}

void check_u(const char* op, const torch::Tensor& u, int64_t dim, const char* legend) {
  TORCH_CHECK(u.defined(), op, ": argument 'u' is an undefined tensor");
  TORCH_CHECK(u.scalar_type() == torch::kFloat32 || u.scalar_type() == torch::kFloat64, op,
              ": argument 'u' must be float32 or float64, got ", u.scalar_type());
  TORCH_CHECK(u.dim() == dim, op, ": argument 'u' must have shape ", legend, ", got ", shape_str(u.sizes()));
}

void check_state_count(const char* op, int64_t N) {
  TORCH_CHECK(N >= 1 && N <= kMaxState, op, ": argument 'A' has N = ", N, " states, expected 1 <= N <= ", kMaxState);
}

constexpr const char* kClassic = "selective_scan";
constexpr const char* kPopulation = "selective_scan_population";

// B or C: (Bsz, N, L) is one group; (Bsz, G, N, L) has G groups.
int64_t check_bc(const char* name, const torch::Tensor& X, const torch::Tensor& u, int64_t N) {
  check_like_u(kClassic, name, X, u);
  const int64_t Bsz = u.size(0), L = u.size(2);
  TORCH_CHECK(X.dim() == 3 || X.dim() == 4, "selective_scan: argument '", name,
              "' must have shape (Bsz, N, L) = ", shape_str({Bsz, N, L}), " or (Bsz, G, N, L), got ",
              shape_str(X.sizes()));
  if (X.dim() == 3) {
    check_shape(kClassic, name, X, {Bsz, N, L}, "(Bsz, N, L)");
    return 1;
  }
  const int64_t G = X.size(1);
  check_shape(kClassic, name, X, {Bsz, G, N, L}, "(Bsz, G, N, L)");
  TORCH_CHECK(G >= 1 && u.size(1) % G == 0, "selective_scan: argument '", name, "' has G = ", G,
              " groups, expected a divisor of D = ", u.size(1));
  return G;
}

void validate(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A, const torch::Tensor& B,
              const torch::Tensor& C, const torch::Tensor& D, const torch::Tensor& z, const torch::Tensor& delta_bias) {
  check_u(kClassic, u, 3, "(Bsz, D, L)");
  const int64_t Bsz = u.size(0), Dm = u.size(1), L = u.size(2);
  check_input(kClassic, "delta", delta, u, {Bsz, Dm, L}, "(Bsz, D, L)");
  check_like_u(kClassic, "A", A, u);
  TORCH_CHECK(A.dim() == 2 && A.size(0) == Dm, "selective_scan: argument 'A' must have shape (D, N) with D = ", Dm,
              ", got ", shape_str(A.sizes()));
  const int64_t N = A.size(1);
  check_state_count(kClassic, N);
  const int64_t G = check_bc("B", B, u, N);
  const int64_t Gc = check_bc("C", C, u, N);
  TORCH_CHECK(G == Gc, "selective_scan: arguments 'B' and 'C' must have the same number of groups, got ", G, " and ",
              Gc);
  check_optional(kClassic, "D", D, u, {Dm}, "(D)");
  check_optional(kClassic, "z", z, u, {Bsz, Dm, L}, "(Bsz, D, L)");
  check_optional(kClassic, "delta_bias", delta_bias, u, {Dm}, "(D)");
}

// The population form; the kernels see its P members' D channels as P*D channels in P groups, B/C
// group p being member p's B/C.
void validate_population(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                         const torch::Tensor& B, const torch::Tensor& C, const torch::Tensor& D, const torch::Tensor& z,
                         const torch::Tensor& delta_bias) {
  const char* op = kPopulation;
  check_u(op, u, 4, "(P, Bsz, D, L)");
  const int64_t P = u.size(0), Bsz = u.size(1), Dm = u.size(2), L = u.size(3);
  check_input(op, "delta", delta, u, {P, Bsz, Dm, L}, "(P, Bsz, D, L)");
  check_like_u(op, "A", A, u);
  TORCH_CHECK(A.dim() == 3 && A.size(0) == P && A.size(1) == Dm, op, ": argument 'A' must have shape (P, D, N) = (", P,
              ", ", Dm, ", N), got ", shape_str(A.sizes()));
  const int64_t N = A.size(2);
  check_state_count(op, N);
  check_input(op, "B", B, u, {P, Bsz, N, L}, "(P, Bsz, N, L)");
  check_input(op, "C", C, u, {P, Bsz, N, L}, "(P, Bsz, N, L)");
  check_optional(op, "D", D, u, {P, Dm}, "(P, D)");
  check_optional(op, "z", z, u, {P, Bsz, Dm, L}, "(P, Bsz, D, L)");
  check_optional(op, "delta_bias", delta_bias, u, {P, Dm}, "(P, D)");
}

// A (Bsz, D, L)-like tensor's strides as the params' batch, group, channel and time strides; with a
// member axis, (P, Bsz, D, L) and the member stride as the group stride. Without a time axis
// (a last step's (Bsz, D) or (P, Bsz, D)) the time stride is 0.
void set_strides(const torch::Tensor& t, bool members, int64_t dim_per_group, bool has_l, int64_t& batch,
                 int64_t& group, int64_t& d, int64_t& l) {
  const int64_t o = members ? 1 : 0;
  batch = t.stride(o), d = t.stride(o + 1);
  group = members ? t.stride(0) : dim_per_group * d;
  l = has_l ? t.stride(o + 2) : 0;
}

}  // namespace

namespace detail {

SelectiveScanParams tensor_params(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                                  const torch::Tensor& B, const torch::Tensor& C, const torch::Tensor& D,
                                  const torch::Tensor& z, const torch::Tensor& delta_bias, bool softplus) {
  // A member axis (the population form): u (P, Bsz, D, L), P groups of D channels.
  const bool members = u.dim() == 4;
  const int64_t o = members ? 1 : 0;
  SelectiveScanParams p;
  p.batch = u.size(o);
  p.dim = members ? u.size(0) * u.size(2) : u.size(1);
  p.seqlen = u.size(o + 2);
  p.dstate = A.size(o + 1);
  p.ngroups = members ? u.size(0) : B.dim() == 4 ? B.size(1) : 1;
  p.dim_per_group = p.dim / p.ngroups;
  p.delta_softplus = softplus;
  const int64_t dpg = p.dim_per_group;
  p.u_ptr = u.data_ptr();
  set_strides(u, members, dpg, true, p.u_batch_stride, p.u_group_stride, p.u_d_stride, p.u_l_stride);
  p.delta_ptr = delta.data_ptr();
  set_strides(delta, members, dpg, true, p.delta_batch_stride, p.delta_group_stride, p.delta_d_stride,
              p.delta_l_stride);
  // A as (dim, N); a population's (P, D, N) A is flat over members (A.stride(0) == D * A.stride(1)),
  // as selective_scan_population ensures, and so are its (P, D) D and delta_bias.
  p.A_ptr = A.data_ptr();
  p.A_d_stride = A.stride(o), p.A_n_stride = A.stride(o + 1);
  // B and C as (Bsz, G, N, L), read from their strides: a (Bsz, N, L) tensor is one group (no
  // unsqueeze view: at RL sizes each view op is host time in every forward and backward); a
  // population's (P, Bsz, N, L) has one group per member.
  const int64_t g = members || B.dim() == 4 ? 1 : 0;         // 1: a group dimension before N and L
  const int64_t bd = members ? 1 : 0, gd = members ? 0 : 1;  // batch and group dimensions
  p.B_ptr = B.data_ptr();
  p.B_batch_stride = B.stride(bd), p.B_group_stride = g ? B.stride(gd) : 0;
  p.B_n_stride = B.stride(1 + g), p.B_l_stride = B.stride(2 + g);
  p.C_ptr = C.data_ptr();
  p.C_batch_stride = C.stride(bd), p.C_group_stride = g ? C.stride(gd) : 0;
  p.C_n_stride = C.stride(1 + g), p.C_l_stride = C.stride(2 + g);
  if (D.defined()) p.D_ptr = D.data_ptr(), p.D_stride = D.stride(o);
  if (delta_bias.defined()) p.delta_bias_ptr = delta_bias.data_ptr(), p.delta_bias_stride = delta_bias.stride(o);
  if (z.defined()) {
    p.z_ptr = z.data_ptr();
    set_strides(z, members, dpg, true, p.z_batch_stride, p.z_group_stride, p.z_d_stride, p.z_l_stride);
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

// Validated inputs (either form) to y; out and, for a backward to come, ypre are allocated here.
torch::Tensor forward_impl(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                           const torch::Tensor& B, const torch::Tensor& C, const torch::Tensor& D,
                           const torch::Tensor& z, const torch::Tensor& delta_bias, bool softplus, bool last_only,
                           torch::Tensor* ypre = nullptr) {
  // Like mamba-ssm, out takes delta's layout: in the block that is (Bsz, L, D) memory, so the
  // out_proj that follows reads it as a plain matrix with no transposed copy. A last step's out is
  // u's sizes without L.
  const bool dense = delta.is_non_overlapping_and_dense();
  torch::Tensor out = last_only ? torch::empty(u.sizes().slice(0, u.dim() - 1), u.options())
                      : dense   ? torch::empty_like(delta)
                                : torch::empty(u.sizes(), u.options());
  SelectiveScanParams p = detail::tensor_params(u, delta, A, B, C, D, z, delta_bias, softplus);
  p.last_only = last_only;
  p.out_ptr = out.data_ptr();
  set_strides(out, u.dim() == 4, p.dim_per_group, !last_only, p.out_batch_stride, p.out_group_stride, p.out_d_stride,
              p.out_l_stride);
  // For a backward to come (ypre given): the pre-gate y, so the backward's recompute needs no
  // per-step output reductions. Only the CPU kernels use it, and only a gated full scan needs it.
  if (ypre && z.defined() && !last_only && u.device().is_cpu()) {
    *ypre = torch::empty({p.batch, p.dim, p.seqlen}, u.options());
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

// u's sizes with the last two exchanged: a (Bsz, D, L) or (P, Bsz, D, L) gradient allocated with
// channels fastest, then transposed back.
torch::Tensor empty_channels_fastest(const torch::Tensor& u, const torch::TensorOptions& opts) {
  const int64_t n = u.dim();
  int64_t s[4];
  for (int64_t i = 0; i < n; ++i) s[i] = u.size(i);
  std::swap(s[n - 2], s[n - 1]);
  return torch::empty(c10::IntArrayRef(s, n), opts).transpose(n - 2, n - 1);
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
  const bool members = u.dim() == 4;  // the population form
  const auto opts = u.options();
  torch::Tensor dout = grads[0];
  if (!dout.defined()) dout = last_only ? torch::zeros(u.sizes().slice(0, u.dim() - 1), opts) : torch::zeros_like(u);
  // The forward validated these; autograd's version counters reject any changed in place since, and
  // the engine has checked dout against out's shape (a second validate() is host time per step).
  SelectiveScanBwdParams p;
  static_cast<SelectiveScanParams&>(p) = detail::tensor_params(u, delta, A, B, C, D, z, delta_bias, softplus);
  p.last_only = last_only;
  const int64_t dpg = p.dim_per_group;
  TORCH_INTERNAL_ASSERT(ypre.defined() || last_only || !z.defined() || u.is_cuda(),
                        "selective_scan: the CPU backward of a gated scan needs the forward's pre-gate y");
  if (ypre.defined()) p.ypre_ptr = ypre.data_ptr();
  p.dout_ptr = dout.data_ptr();
  set_strides(dout, members, dpg, !last_only, p.dout_batch_stride, p.dout_group_stride, p.dout_d_stride,
              p.dout_l_stride);
  // On the CPU du / ddelta / dz take their inputs' layout where channels are fastest (in the Mamba
  // block, (Bsz, L, D) memory, or (P, Bsz, L, D) for a population), so the elementwise and GEMM
  // backward steps after the scan read them without strided loops or copies; those three are
  // allocated on their own. Every other gradient, and on CUDA (whose kernels write contiguous
  // (Bsz, D, L)) all of them, comes from one GradPool.
  detail::GradPool pool;
  const auto channels_fastest = [&](const torch::Tensor& x) {
    return !u.is_cuda() && x.stride(x.dim() - 2) < x.stride(x.dim() - 1);
  };
  const auto add_bdl = [&](const torch::Tensor& x) {
    return !x.defined() || channels_fastest(x) ? -1 : pool.add(u.sizes());
  };
  const int iu = add_bdl(u), idelta = add_bdl(delta), iz = add_bdl(z);
  const int iA = pool.add(A.sizes());  // (dim, N) contiguous, as the kernels write it
  // The kernels write dB and dC as contiguous (Bsz, G, N, L): B's and C's own shape in the classic
  // form; a population's (P, Bsz, N, L) B and C are that (G = P) with the leading dimensions exchanged.
  const auto add_bc = [&](const torch::Tensor& X) {
    return members ? pool.add({p.batch, p.ngroups, p.dstate, p.seqlen}, /*swap_leading=*/true) : pool.add(X.sizes());
  };
  const int iB = add_bc(B), iC = add_bc(C);
  const int iD = D.defined() ? pool.add(D.sizes()) : -1;
  const int ibias = delta_bias.defined() ? pool.add(delta_bias.sizes()) : -1;
  pool.allocate(opts);
  const auto bdl = [&](const torch::Tensor& x, int i) {
    if (!x.defined()) return torch::Tensor();
    return i >= 0 ? pool.get(i) : empty_channels_fastest(u, opts);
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
    set_strides(dz, members, dpg, true, p.dz_batch_stride, p.dz_group_stride, p.dz_d_stride, p.dz_l_stride);
  }
  set_strides(du, members, dpg, true, p.du_batch_stride, p.du_group_stride, p.du_d_stride, p.du_l_stride);
  set_strides(ddelta, members, dpg, true, p.ddelta_batch_stride, p.ddelta_group_stride, p.ddelta_d_stride,
              p.ddelta_l_stride);
  if (ddelta_bias.defined()) p.ddelta_bias_ptr = ddelta_bias.data_ptr();
  run_bwd(p, u);
  return {du, ddelta, dA, dB, dC, dD, dz, ddelta_bias};
}

// Validated inputs of either form to y: acting and target-network passes, where no input needs a
// gradient, skip the autograd node entirely.
torch::Tensor scan(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A, const torch::Tensor& B,
                   const torch::Tensor& C, const torch::Tensor& D, const torch::Tensor& z,
                   const torch::Tensor& delta_bias, bool delta_softplus, bool last_only) {
  const bool needs_grad = torch::GradMode::is_enabled() &&
                          (u.requires_grad() || delta.requires_grad() || A.requires_grad() || B.requires_grad() ||
                           C.requires_grad() || (D.defined() && D.requires_grad()) ||
                           (z.defined() && z.requires_grad()) || (delta_bias.defined() && delta_bias.requires_grad()));
  if (!needs_grad) return forward_impl(u, delta, A, B, C, D, z, delta_bias, delta_softplus, last_only);
  return forward_with_node(u, delta, A, B, C, D, z, delta_bias, delta_softplus, last_only);
}

torch::Tensor classic(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                      const torch::Tensor& B, const torch::Tensor& C, const c10::optional<torch::Tensor>& D,
                      const c10::optional<torch::Tensor>& z, const c10::optional<torch::Tensor>& delta_bias,
                      bool delta_softplus, bool last_only) {
  const torch::Tensor Dt = value_or_undefined(D), zt = value_or_undefined(z), bt = value_or_undefined(delta_bias);
  validate(u, delta, A, B, C, Dt, zt, bt);
  return scan(u, delta, A, B, C, Dt, zt, bt, delta_softplus, last_only);
}

// A (P, D, N), D or delta_bias (P, D) as the kernels' P*D channels: member p's rows must follow
// member p - 1's at D channel strides. Other layouts (views of a flat parameter buffer, say) are
// copied, autograd recording the copy; these tensors are small.
torch::Tensor members_flat(const torch::Tensor& t) {
  if (!t.defined() || t.size(0) == 1 || t.stride(0) == t.size(1) * t.stride(1)) return t;
  return t.contiguous();
}

torch::Tensor population(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                         const torch::Tensor& B, const torch::Tensor& C, const c10::optional<torch::Tensor>& D,
                         const c10::optional<torch::Tensor>& z, const c10::optional<torch::Tensor>& delta_bias,
                         bool delta_softplus, bool last_only) {
  const torch::Tensor Dt = value_or_undefined(D), zt = value_or_undefined(z), bt = value_or_undefined(delta_bias);
  validate_population(u, delta, A, B, C, Dt, zt, bt);
  TORCH_CHECK(!last_only || u.size(3) > 0,
              "selective_scan_population_last: argument 'u' must have at least one time step (L >= 1), got shape ",
              shape_str(u.sizes()));
  if (!u.device().is_cpu())
    return detail::selective_scan_population_composed(u, delta, A, B, C, D, z, delta_bias, delta_softplus, last_only);
  return scan(u, delta, members_flat(A), B, C, members_flat(Dt), zt, members_flat(bt), delta_softplus, last_only);
}

}  // namespace

torch::Tensor selective_scan(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                             const torch::Tensor& B, const torch::Tensor& C, const c10::optional<torch::Tensor>& D,
                             const c10::optional<torch::Tensor>& z, const c10::optional<torch::Tensor>& delta_bias,
                             bool delta_softplus) {
  return classic(u, delta, A, B, C, D, z, delta_bias, delta_softplus, /*last_only=*/false);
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
    return classic(u, delta, A, B, C, D, z, delta_bias, delta_softplus, false).select(2, u.size(2) - 1);
  return classic(u, delta, A, B, C, D, z, delta_bias, delta_softplus, /*last_only=*/true);
}

torch::Tensor selective_scan_population(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                                        const torch::Tensor& B, const torch::Tensor& C,
                                        const c10::optional<torch::Tensor>& D, const c10::optional<torch::Tensor>& z,
                                        const c10::optional<torch::Tensor>& delta_bias, bool delta_softplus) {
  return population(u, delta, A, B, C, D, z, delta_bias, delta_softplus, /*last_only=*/false);
}

torch::Tensor selective_scan_population_last(const torch::Tensor& u, const torch::Tensor& delta, const torch::Tensor& A,
                                             const torch::Tensor& B, const torch::Tensor& C,
                                             const c10::optional<torch::Tensor>& D,
                                             const c10::optional<torch::Tensor>& z,
                                             const c10::optional<torch::Tensor>& delta_bias, bool delta_softplus) {
  return population(u, delta, A, B, C, D, z, delta_bias, delta_softplus, /*last_only=*/true);
}

namespace detail {

// The CUDA kernels take one (Bsz, D, L) layout, so there the population runs as one classic scan of
// P*D channels in P B/C groups: u, delta, z regrouped to (Bsz, P*D, L) (a view when P = 1, a copy
// otherwise), B and C permuted to (Bsz, P, N, L) (a view), A, D, delta_bias flattened over members.
// Autograd differentiates the regrouping.
torch::Tensor selective_scan_population_composed(const torch::Tensor& u, const torch::Tensor& delta,
                                                 const torch::Tensor& A, const torch::Tensor& B, const torch::Tensor& C,
                                                 const c10::optional<torch::Tensor>& D,
                                                 const c10::optional<torch::Tensor>& z,
                                                 const c10::optional<torch::Tensor>& delta_bias, bool delta_softplus,
                                                 bool last_only) {
  const int64_t P = u.size(0), Bsz = u.size(1), Dm = u.size(2), L = u.size(3), N = A.size(2);
  const auto channels = [&](const torch::Tensor& x) { return x.permute({1, 0, 2, 3}).reshape({Bsz, P * Dm, L}); };
  const auto flat = [&](const c10::optional<torch::Tensor>& x) {
    return x ? c10::optional<torch::Tensor>(x->reshape({P * Dm})) : c10::nullopt;
  };
  const c10::optional<torch::Tensor> zc = z ? c10::optional<torch::Tensor>(channels(*z)) : c10::nullopt;
  const auto scan_fn = last_only ? selective_scan_last : selective_scan;
  const torch::Tensor y = scan_fn(channels(u), channels(delta), A.reshape({P * Dm, N}), B.permute({1, 0, 2, 3}),
                                  C.permute({1, 0, 2, 3}), flat(D), zc, flat(delta_bias), delta_softplus);
  if (last_only) return y.view({Bsz, P, Dm}).permute({1, 0, 2});
  return y.view({Bsz, P, Dm, L}).permute({1, 0, 2, 3});
}

}  // namespace detail

}  // namespace mdqn::ops
