// [cuda] tests of the chunked long-sequence forward of ops::selective_scan, forced at every length,
// against the CPU op at its boundaries and against the sequential kernel at a large shape; the
// kernel chosen by shape; the last-step form on CUDA.
// Compiled only when MDQN_HAS_CUDA_OPS; each case returns with a WARN when no CUDA device is present.
#include "tests/models/selective_scan_cuda_cases.h"

using namespace mdqn::testing::scan_cuda;  // NOLINT(build/namespaces): the cases' helpers

namespace {
using mdqn::ops::cuda::FwdKernel;
// Forces the forward onto one kernel for a scope (force_fwd_kernel, read by the launcher per call).
struct ForceFwdKernel {
  explicit ForceFwdKernel(FwdKernel k) { mdqn::ops::cuda::force_fwd_kernel(k); }
  ~ForceFwdKernel() { mdqn::ops::cuda::force_fwd_kernel(std::nullopt); }
};
}  // namespace

TEST_CASE("selective_scan cuda: the chunked long-sequence forward matches the CPU op at its boundaries, forced at "
          "every length", "[models][selective_scan][cuda]") {
  if (!have_cuda()) return;
  const ForceFwdKernel force(FwdKernel::kChunked);
  uint64_t seed = 1000;
  SECTION("lengths around its 64-step scans, 128-step tiles and 2048") {
    // D = 70: a block holds 64 channels, so the second block of each group is ragged.
    for (int64_t L : {1, 5, 63, 64, 65, 127, 128, 129, 255, 256, 257, 2047, 2048, 2049, 4097}) {
      Shape s;
      s.Dm = 70, s.L = L, s.N = L % 2 ? 5 : 16, s.G = L % 3 ? 1 : 2;
      check_against_cpu(s, seed++);
    }
  }
  SECTION("every combination of D, z, delta_bias and softplus; N 1 and 16") {
    for (int mask = 0; mask < 16; ++mask) {
      Shape s;
      s.L = 300, s.N = mask % 2 ? 1 : 16, s.Dm = 8;
      s.has_D = mask & 1, s.has_z = mask & 2, s.has_bias = mask & 4, s.softplus = mask & 8;
      check_against_cpu(s, seed++);
    }
  }
  SECTION("strided inputs and edge values") {
    Shape s;
    s.Bsz = 3, s.Dm = 8, s.L = 301, s.N = 16, s.G = 2;
    auto in = make_inputs(s, 1100);
    for (int i : {0, 1, 6}) in[i] = in[i].transpose(0, 1).contiguous().transpose(0, 1);
    for (int i : {3, 4}) in[i] = torch::cat({in[i], in[i]}, -1).narrow(-1, 1, s.L);  // no 16-byte loads
    check_against_cpu(s, 1100, 1.0, &in);
    auto big = make_inputs(s, 1101);
    big[1] = big[1] + 25.0, big[2] = big[2] * 0.01;  // softplus identity branch
    // dt ~ 25 over 301 steps makes dA a sum of large terms with cancellation; the (unchanged)
    // backward kernel's float32 dA lands 0.25% off the float64 one there (seen on H100), so this
    // case widens the tolerances; out, the chunked forward's own output, meets them at scale 1.
    check_against_cpu(s, 1101, 4.0, &big);
    auto neg = make_inputs(s, 1102);
    neg[1] = neg[1] - 30.0;  // softplus series branch, decay -> 1
    check_against_cpu(s, 1102, 1.0, &neg);
    auto mid = make_inputs(s, 1103);
    mid[1] = mid[1] * 8.0 - 7.0;  // both sides of the series' -5 switch
    check_against_cpu(s, 1103, 1.0, &mid);
    auto under = make_inputs(s, 1104);
    under[2] = under[2] * 400.0 - 100.0;  // decay underflows to 0
    check_against_cpu(s, 1104, 1.0, &under);
  }
}

TEST_CASE("selective_scan cuda: the forward kernel chosen by shape", "[models][selective_scan][cuda]") {
  using mdqn::ops::cuda::fwd_kernel_for;
  mdqn::ops::SelectiveScanParams p;
  p.batch = 16, p.dim = 2048, p.seqlen = 4096, p.dstate = 16;
  CHECK(fwd_kernel_for(p) == FwdKernel::kChunked);
  p.seqlen = mdqn::ops::cuda::kChunkedFwdMinLen;
  CHECK(fwd_kernel_for(p) == FwdKernel::kChunked);
  p.seqlen = 8;
  CHECK(fwd_kernel_for(p) == FwdKernel::kSequential);  // the RL regime
  p.seqlen = 4096, p.dstate = 32;
  CHECK(fwd_kernel_for(p) == FwdKernel::kSequential);  // N > 16: only the sequential kernel
  {
    const ForceFwdKernel force(FwdKernel::kChunked);
    CHECK(fwd_kernel_for(p) == FwdKernel::kSequential);  // forcing stays within the chunked kernel's limits
    p.dstate = 16, p.seqlen = 8;
    CHECK(fwd_kernel_for(p) == FwdKernel::kChunked);
  }
  CHECK(fwd_kernel_for(p) == FwdKernel::kSequential);  // the shape rule again
}

TEST_CASE("selective_scan cuda: the chunked and sequential forwards agree on the large-shape pattern",
          "[models][selective_scan][cuda]") {
  if (!have_cuda()) return;
  // Wide enough for many blocks per batch row, long enough for many tiles; a CPU float64 reference
  // at this size would be slow, so the two CUDA kernels are compared with each other.
  const Shape s{4, 256, 4096, 16, 1};
  const auto in = make_inputs(s, 1200);
  const std::vector<torch::Tensor> x = on_cuda(in);
  torch::NoGradGuard no_grad;
  const auto call = [&] { return scan(x, true).cpu(); };
  torch::Tensor seq;
  {
    const ForceFwdKernel f(FwdKernel::kSequential);
    seq = call();
  }
  const ForceFwdKernel f(FwdKernel::kChunked);
  CHECK(mismatch(call().to(torch::kFloat64), seq.to(torch::kFloat64), 6e-4, 2e-3) == "");
}

TEST_CASE("selective_scan_last cuda: the last column of the CUDA scan, and its gradients, against the CPU op",
          "[cuda][models][selective_scan]") {
  if (!have_cuda()) return;
  // On CUDA the last-step form is the full kernel plus a select; (B, L, D)-strided inputs as the
  // Mamba block passes them, so the CPU side also runs its layout-following gradient outputs.
  torch::manual_seed(7);
  const int64_t Bsz = 4, L = 8, Dm = 64, N = 32;
  const torch::Tensor xz = torch::randn({Bsz, L, 2 * Dm}), dl = 0.5 * torch::rand({Bsz, L, Dm});
  const torch::Tensor bc = torch::randn({Bsz, L, 2 * N});
  const torch::Tensor A = -0.5 * torch::rand({Dm, N}), D = torch::randn({Dm}), bias = 0.5 * torch::rand({Dm});
  const torch::Tensor g = torch::randn({Bsz, Dm});
  std::vector<std::vector<torch::Tensor>> grads;
  std::vector<torch::Tensor> outs;
  for (torch::Device dev : {torch::Device(torch::kCPU), torch::Device(torch::kCUDA)}) {
    std::vector<torch::Tensor> leaf;
    for (const auto& t : {xz, dl, bc, A, D, bias}) leaf.push_back(t.to(dev).detach().requires_grad_(true));
    const torch::Tensor y = mdqn::ops::selective_scan_last(
        leaf[0].narrow(2, 0, Dm).transpose(1, 2), leaf[1].transpose(1, 2), leaf[3], leaf[2].narrow(2, 0, N).transpose(1, 2),
        leaf[2].narrow(2, N, N).transpose(1, 2), leaf[4], leaf[0].narrow(2, Dm, Dm).transpose(1, 2), leaf[5], true);
    REQUIRE(y.sizes() == c10::IntArrayRef({Bsz, Dm}));
    y.backward(g.to(dev));
    outs.push_back(y.detach().cpu());
    grads.emplace_back();
    for (const auto& t : leaf) grads.back().push_back(t.grad().cpu());
  }
  CHECK(mismatch(outs[1], outs[0], 6e-4, 2e-3) == "");
  const char* names[] = {"dxz", "ddelta", "dBC", "dA", "dD", "ddelta_bias"};
  for (size_t i = 0; i < grads[0].size(); ++i) {
    INFO(names[i]);
    CHECK(mismatch(grads[1][i], grads[0][i], 3e-3, 1e-2) == "");
  }
}
