// The CUDA selective-scan kernels (chunked and sequential forwards; the backward and its reductions), their source run on the CPU by tests/models/cuda_host_emulation.h, against the CPU op
// in float64. CI has no GPU: this checks what can go wrong in their indexing, tiling, shared-memory
// staging, channel and length boundaries and 16-byte paths without one. The [cuda] cases
// (selective_scan_cuda_test.cpp) remain the word on the hardware: memory ordering, the approximate
// exp2, speed.
#include "tests/support/catch_torch.h"
// clang-format off: the emulation goes before any kernel header
#include "tests/models/cuda_host_emulation.h"
// clang-format on

#include <algorithm>
#include <limits>
#include <string>

#include "models/ops/selective_scan/selective_scan_bwd_launch.cuh"
#include "models/ops/selective_scan/selective_scan_fwd_launch.cuh"
#include "models/ops/selective_scan/selective_scan_tensor_params.h"
#include "tests/models/scan_test_inputs.h"
#include "tests/models/tensor_checks.h"

namespace {

namespace emu = mdqn::testing::cuda_emu;
namespace kd = mdqn::ops::cuda::detail;
using mdqn::ops::SelectiveScanParams;
using mdqn::testing::mismatch;
using namespace mdqn::testing::scan;

// The params the op passes its kernels for these tensors, writing into out.
SelectiveScanParams params_of(const Inputs& in, const torch::Tensor& out, bool softplus) {
  SelectiveScanParams p = mdqn::ops::detail::tensor_params(in.u, in.delta, in.A, in.B, in.C, in.D,
                                                           in.z, in.bias, softplus);
  p.out_ptr = out.data_ptr();
  p.out_batch_stride = out.stride(0), p.out_d_stride = out.stride(1), p.out_l_stride = out.stride(2);
  p.out_group_stride = p.dim_per_group * p.out_d_stride;
  return p;
}

using mdqn::ops::cuda::FwdKernel;
std::string name_of(FwdKernel k) { return k == FwdKernel::kSequential ? "sequential" : "chunked"; }

// One forward through launch_fwd_f32's own launch sequence (run_fwd_f32: its instances, grids and
// vec mask) with kernel k forced, into an output poisoned with NaN so that any element left unwritten
// shows.
torch::Tensor run_emulated(FwdKernel k, const Inputs& in, bool softplus) {
  const torch::Tensor out = torch::full(in.u.sizes(), std::numeric_limits<float>::quiet_NaN());
  kd::run_fwd_f32(params_of(in, out, softplus), k, emu::HostLaunch{});
  return out;
}

// The backward through launch_bwd_f32's own launch sequence (run_bwd_f32: checkpoint pass, gradient
// pass, the reductions over a group's blocks and over the batch). Gradients start as NaN.
std::vector<torch::Tensor> run_emulated_bwd(const Inputs& in, const torch::Tensor& dout, bool softplus) {
  namespace mc = mdqn::ops::cuda;
  const torch::Tensor out = torch::empty(in.u.sizes());  // the backward reads no forward output
  mdqn::ops::SelectiveScanBwdParams p;
  static_cast<SelectiveScanParams&>(p) = params_of(in, out, softplus);
  p.dout_ptr = dout.data_ptr();
  p.dout_batch_stride = dout.stride(0), p.dout_d_stride = dout.stride(1), p.dout_l_stride = dout.stride(2);
  p.dout_group_stride = p.dim_per_group * p.dout_d_stride;
  const auto blank = [](at::IntArrayRef sizes) { return torch::full(sizes, std::numeric_limits<float>::quiet_NaN()); };
  torch::Tensor du = blank(in.u.sizes()), ddelta = blank(in.u.sizes()), dA = blank(in.A.sizes());
  torch::Tensor dB = blank(in.B.sizes()), dC = blank(in.C.sizes()), dD, dz, ddb;  // contiguous (Bsz, G, N, L)
  p.du_ptr = du.data_ptr(), p.ddelta_ptr = ddelta.data_ptr(), p.dA_ptr = dA.data_ptr();
  p.dB_ptr = dB.data_ptr(), p.dC_ptr = dC.data_ptr();
  p.du_batch_stride = du.stride(0), p.du_d_stride = du.stride(1), p.du_l_stride = du.stride(2);
  p.ddelta_batch_stride = ddelta.stride(0), p.ddelta_d_stride = ddelta.stride(1), p.ddelta_l_stride = ddelta.stride(2);
  p.du_group_stride = p.dim_per_group * p.du_d_stride, p.ddelta_group_stride = p.dim_per_group * p.ddelta_d_stride;
  if (in.D.defined()) dD = blank(in.D.sizes()), p.dD_ptr = dD.data_ptr();
  if (in.bias.defined()) ddb = blank(in.bias.sizes()), p.ddelta_bias_ptr = ddb.data_ptr();
  if (in.z.defined()) {
    dz = blank(in.z.sizes()), p.dz_ptr = dz.data_ptr();
    p.dz_batch_stride = dz.stride(0), p.dz_d_stride = dz.stride(1), p.dz_l_stride = dz.stride(2);
    p.dz_group_stride = p.dim_per_group * p.dz_d_stride;
  }
  const mc::ScanBwdWorkspaceSizes sizes = mc::bwd_workspace_sizes(p);
  const auto scratch = [&](int64_t n) { return blank({std::max<int64_t>(n, 1)}); };
  torch::Tensor states = scratch(sizes.states), dB_part = scratch(sizes.bc_part), dC_part = scratch(sizes.bc_part);
  torch::Tensor dA_part = scratch(sizes.row_part), dD_part = scratch(p.batch * p.dim),
                ddb_part = scratch(p.batch * p.dim);
  mc::ScanBwdWorkspace ws;
  ws.states = sizes.states ? states.data_ptr<float>() : nullptr;
  ws.dB_part = sizes.bc_part ? dB_part.data_ptr<float>() : nullptr;
  ws.dC_part = sizes.bc_part ? dC_part.data_ptr<float>() : nullptr;
  ws.dA_part = dA_part.data_ptr<float>();
  ws.dD_part = p.dD_ptr ? dD_part.data_ptr<float>() : nullptr;
  ws.ddelta_bias_part = p.ddelta_bias_ptr ? ddb_part.data_ptr<float>() : nullptr;
  kd::run_bwd_f32(p, ws, emu::HostLaunch{});
  return {du, ddelta, dA, dB.view(in.B.sizes()), dC.view(in.C.sizes()), dD, dz, ddb};
}

// float32 tolerances of mamba-ssm's tests, as the [cuda] cases use.
void check(FwdKernel k, const Case& c, const Inputs& in, const std::string& what = "") {
  INFO(name_of(k) << " " << describe(c) << " Bsz=" << c.Bsz << " Dm=" << c.Dm << " " << what);
  const torch::Tensor got = run_emulated(k, in, c.softplus);
  torch::NoGradGuard no_grad;  // with_grad's float64 copies, no graph
  const torch::Tensor ref = run_fused(with_grad(in, torch::kFloat64), c.softplus);
  CHECK(got.isfinite().all().item<bool>());
  CHECK(mismatch(got, ref, 6e-4, 2e-3) == "");
}

// u, delta and z laid out (D, Bsz, L) as the Mamba block passes them; B and C at an odd offset (no
// 16-byte loads or stores of them).
Inputs strided(const Case& c) {
  Inputs in = make_inputs(c, torch::kFloat32);
  for (torch::Tensor* t : {&in.u, &in.delta, &in.z})
    if (t->defined()) *t = t->transpose(0, 1).contiguous().transpose(0, 1);
  for (torch::Tensor* t : {&in.B, &in.C}) *t = torch::cat({*t, *t}, -1).narrow(-1, 1, c.L);
  return in;
}

}  // namespace

TEST_CASE("selective_scan cuda emulated: the chunked forward matches the CPU op",
          "[models][selective_scan][emulated]") {
  // Lengths around the 16-step lanes, the 64-step chunks and the 128-step tiles (each block is 256
  // host threads rendezvousing at every shuffle); 70 channels in 2 groups: two 64-channel blocks per
  // group, the second one part past the group's end.
  for (int64_t L : {1, 17, 33, 64, 65, 129, 200, 300}) {
    Case c;
    c.L = L, c.N = L % 2 ? 16 : 5, c.Bsz = 1, c.Dm = L == 300 ? 140 : 24, c.G = L == 300 ? 2 : 1;
    check(FwdKernel::kChunked, c, L == 129 ? strided(c) : make_inputs(c, torch::kFloat32), L == 129 ? "strided" : "");
  }
  for (int mask = 0; mask < 16; ++mask) {  // every combination of D, z, delta_bias and softplus
    Case c;
    c.L = 77, c.N = mask % 2 ? 1 : 16, c.Bsz = 1, c.Dm = 8;
    c.has_D = mask & 1, c.has_z = mask & 2, c.has_bias = mask & 4, c.softplus = mask & 8;
    check(FwdKernel::kChunked, c, make_inputs(c, torch::kFloat32));
  }
  Case c;
  c.L = 131, c.N = 16, c.Bsz = 1, c.Dm = 24;
  Inputs big = make_inputs(c, torch::kFloat32);
  big.delta = big.delta + 25.0, big.A = big.A * 0.01;  // softplus identity branch
  check(FwdKernel::kChunked, c, big, "delta > 20");
  Inputs under = make_inputs(c, torch::kFloat32);
  under.A = under.A * 400.0 - 100.0;  // decays underflow to 0
  check(FwdKernel::kChunked, c, under, "decay underflow");
}

TEST_CASE("selective_scan cuda emulated: the sequential (RL-shape) forward matches the CPU op",
          "[models][selective_scan][emulated]") {
  for (int64_t N : {1, 4, 16, 32, 33})
    for (int64_t L : {1, 8, 13}) {
      Case c;
      c.L = L, c.N = N, c.G = N == 16 ? 2 : 1, c.Bsz = 2, c.Dm = 12;
      check(FwdKernel::kSequential, c, make_inputs(c, torch::kFloat32));
    }
}

TEST_CASE("selective_scan cuda emulated: the backward matches the CPU op's gradients",
          "[models][selective_scan][emulated]") {
  // Register chunks of 2-8 steps (one chunk, several, a partial last one), N over the lane mappings,
  // 2 groups, a batch of 2 (the reduction over the batch); at N = 4, 70 channels per group make two
  // blocks per group (the reduction over a group's blocks).
  struct Shape {
    int64_t N, L, Dm;
  };
  for (const Shape sh :
       {Shape{1, 21, 12}, Shape{4, 8, 140}, Shape{4, 21, 140}, Shape{16, 1, 12}, Shape{16, 21, 12}, Shape{33, 13, 4}}) {
    Case c;
    c.L = sh.L, c.N = sh.N, c.G = 2, c.Bsz = 2, c.Dm = sh.Dm;
    c.has_z = sh.L != 8, c.has_D = sh.N != 16, c.has_bias = sh.L != 21;
    INFO(describe(c) << " Bsz=" << c.Bsz << " Dm=" << c.Dm);
    const Inputs in = make_inputs(c, torch::kFloat32);
    const torch::Tensor dout = torch::randn(in.u.sizes());
    Inputs ref = with_grad(in, torch::kFloat64);
    run_fused(ref, c.softplus).backward(dout.to(torch::kFloat64));
    const std::vector<torch::Tensor> want = grads(ref);
    // du, ddelta, dA, dB, dC, dD, dz, ddelta_bias: the [cuda] cases' tolerances
    const char* names[] = {"du", "ddelta", "dA", "dB", "dC", "dD", "dz", "ddelta_bias"};
    const double rt[] = {1.2e-3, 3e-3, 1e-3, 6e-4, 6e-4, 1e-3, 1e-3, 1e-3};
    const double at[] = {4e-3, 2e-2, 5e-3, 2e-3, 2e-3, 1e-3, 1e-3, 1e-3};
    const std::vector<torch::Tensor> got = run_emulated_bwd(in, dout, c.softplus);
    for (size_t i = 0; i < 8; ++i) {
      INFO(names[i]);
      REQUIRE(want[i].defined() == got[i].defined());
      if (!want[i].defined()) continue;
      CHECK(got[i].isfinite().all().item<bool>());
      CHECK(mismatch(got[i], want[i], rt[i], at[i]) == "");
    }
  }
}
