#pragma once
// Shared by the [cuda] tests of ops::selective_scan (selective_scan_cuda_test.cpp,
// selective_scan_cuda_long_test.cpp): the case shape, mamba-ssm's input distribution, leaf copies on a
// device, one forward and backward, and the comparison of a CUDA float32 run against the CPU op in
// float64 with mamba-ssm's float32 tolerances. Compiled only when MDQN_HAS_CUDA_OPS.
#include "tests/support/catch_torch.h"

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "models/ops/selective_scan.h"
#include "models/ops/selective_scan/selective_scan_cuda.h"
#include "tests/models/tensor_checks.h"

namespace mdqn::testing::scan_cuda {

using mdqn::testing::mismatch;

struct Shape {
  int64_t Bsz = 2, Dm = 4, L = 128, N = 8, G = 1;
  bool has_D = true, has_z = true, has_bias = true, softplus = true;
};

inline std::string describe(const Shape& s) {
  return "Bsz=" + std::to_string(s.Bsz) + " D=" + std::to_string(s.Dm) + " L=" + std::to_string(s.L) +
         " N=" + std::to_string(s.N) + " G=" + std::to_string(s.G) + " hasD=" + std::to_string(s.has_D) +
         " z=" + std::to_string(s.has_z) + " bias=" + std::to_string(s.has_bias) +
         " softplus=" + std::to_string(s.softplus);
}

// Inputs as in mamba-ssm's test_selective_scan (A = -0.5 U, delta = 0.5 U, bias = 0.5 U, rest N(0,1)),
// float32 on the CPU, drawn from a fresh seed per case.
inline std::vector<torch::Tensor> make_inputs(const Shape& s, uint64_t seed) {
  torch::manual_seed(seed);
  const auto o = torch::TensorOptions().dtype(torch::kFloat32);
  const std::vector<int64_t> bc = s.G == 1 ? std::vector<int64_t>{s.Bsz, s.N, s.L}
                                           : std::vector<int64_t>{s.Bsz, s.G, s.N, s.L};
  std::vector<torch::Tensor> in = {torch::randn({s.Bsz, s.Dm, s.L}, o), 0.5 * torch::rand({s.Bsz, s.Dm, s.L}, o),
                                   -0.5 * torch::rand({s.Dm, s.N}, o),  torch::randn(bc, o),
                                   torch::randn(bc, o),                 torch::Tensor(),
                                   torch::Tensor(),                     torch::Tensor()};
  if (s.has_D) in[5] = torch::randn({s.Dm}, o);
  if (s.has_z) in[6] = torch::randn({s.Bsz, s.Dm, s.L}, o);
  if (s.has_bias) in[7] = 0.5 * torch::rand({s.Dm}, o);
  return in;
}

inline c10::optional<torch::Tensor> opt(const torch::Tensor& t) {
  return t.defined() ? c10::optional<torch::Tensor>(t) : c10::nullopt;
}

// Leaf copies of `in` on `device` in `dtype`, requiring grad.
inline std::vector<torch::Tensor> leaves(const std::vector<torch::Tensor>& in, torch::Device device, torch::Dtype dtype) {
  std::vector<torch::Tensor> out;
  for (const auto& t : in)
    out.push_back(t.defined() ? t.to(device, dtype).detach().requires_grad_(true) : torch::Tensor());
  return out;
}

// Copies of `in` on the GPU (same dtype, no grad); absent inputs stay absent.
inline std::vector<torch::Tensor> on_cuda(const std::vector<torch::Tensor>& in) {
  std::vector<torch::Tensor> x;
  for (const auto& t : in) x.push_back(t.defined() ? t.to(torch::kCUDA) : t);
  return x;
}

// The op on the 8 inputs u, delta, A, B, C, D, z, delta_bias (the last three may be undefined).
inline torch::Tensor scan(const std::vector<torch::Tensor>& x, bool softplus) {
  return mdqn::ops::selective_scan(x[0], x[1], x[2], x[3], x[4], opt(x[5]), opt(x[6]), opt(x[7]), softplus);
}

// Output and the gradients of the 8 inputs (undefined where the input is absent) for upstream g.
inline std::vector<torch::Tensor> run(const std::vector<torch::Tensor>& x, const torch::Tensor& g, bool softplus) {
  torch::Tensor out = scan(x, softplus);
  out.backward(g);
  std::vector<torch::Tensor> r = {out.detach()};
  for (const auto& t : x) r.push_back(t.defined() ? t.grad() : torch::Tensor());
  return r;
}

inline bool have_cuda() {
  if (torch::cuda::is_available()) return true;
  WARN("no CUDA device: [cuda] selective_scan checks skipped");
  return false;
}

// CUDA float32 vs CPU float64 with mamba-ssm's float32 tolerances; `scale` widens all.
inline void check_against_cpu(const Shape& s, uint64_t seed, double scale = 1.0,
                       const std::vector<torch::Tensor>* given = nullptr) {
  INFO(describe(s) << " seed=" << seed);
  const std::vector<torch::Tensor> in = given ? *given : make_inputs(s, seed);
  const torch::Tensor g = torch::randn({s.Bsz, s.Dm, s.L});
  const auto ref = run(leaves(in, torch::kCPU, torch::kFloat64), g.to(torch::kFloat64), s.softplus);
  const auto got = run(leaves(in, torch::kCUDA, torch::kFloat32), g.to(torch::kCUDA), s.softplus);
  const double rtol = 6e-4 * scale, atol = 2e-3 * scale;
  const double rtolw = (s.has_z ? std::max(1e-3, 6e-4) : 1e-3) * scale;
  const double atolw = (s.has_z ? std::max(1e-3, 2e-3) : 1e-3) * scale;
  // out, du, ddelta, dA, dB, dC, dD, dz, ddelta_bias
  const char* names[] = {"out", "du", "ddelta", "dA", "dB", "dC", "dD", "dz", "ddelta_bias"};
  const double rt[] = {rtol, 2 * rtol, 5 * rtol, rtolw, rtol, rtol, rtolw, rtolw, rtolw};
  const double at[] = {atol, 2 * atol, 10 * atol, 5 * atolw, atol, atol, atolw, atolw, atolw};
  for (size_t i = 0; i < 9; ++i) {
    INFO(names[i]);
    REQUIRE(ref[i].defined() == got[i].defined());
    if (!ref[i].defined()) continue;
    const torch::Tensor a = got[i].cpu();
    CHECK(a.isfinite().all().item<bool>());
    // dA[d, n] sums lambda_t dt_t a_t h_{t-1} over Bsz * L steps, and a slowly decaying channel
    // carries each decay's rounding through ~1/(1 - a) steps of h and lambda, so an element that
    // cancels down to a small value keeps an error set by the large ones. Measured at L = 2047
    // (seed 1101, max |dA| 3e5): the backward's own source on the CPU (emulation) lands 0.007 off at
    // dA = 70.27; with its exp2f given +-2 ulp of noise, 0.05; with a 1-ulp bias, 0.17; the H100
    // (exp2f: 2 ulp), 0.09, over the elementwise 0.01 + 1e-3 |dA|. So dA's atol adds 1e-6 of its
    // largest element (a norm-wise term, as GEMM tolerances carry); the other gradients keep
    // mamba-ssm's elementwise tolerances.
    const double atol = i == 3 ? at[i] + 1e-6 * ref[i].abs().max().item<double>() : at[i];
    CHECK(mismatch(a, ref[i], rt[i], atol) == "");
  }
}

}  // namespace mdqn::testing::scan_cuda
