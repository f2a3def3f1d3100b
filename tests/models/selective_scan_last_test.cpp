// Tests of ops::selective_scan_last, the last-time-step form the encoders use: the same value as
// the full scan's last column and the same gradients as the full scan with an upstream gradient
// that is zero before the last step, over both CPU kernels (row kernels and generic loops), both
// ISAs, float32 and float64; plus its bad-input errors.
#include "tests/models/catch_torch.h"

#include <cstdlib>
#include <string>
#include <vector>

#include "models/ops/selective_scan.h"
#include "models/ops/selective_scan/selective_scan_cpu.h"
#include "tests/models/scan_test_inputs.h"
#include "tests/models/tensor_checks.h"

namespace {

using mdqn::testing::mismatch;
using namespace mdqn::testing::scan;

torch::Tensor run_last(const Inputs& in, bool softplus) {
  return mdqn::ops::selective_scan_last(in.u, in.delta, in.A, in.B, in.C, opt(in.D), opt(in.z), opt(in.bias),
                                        softplus);
}

void check_last_against_full(const Case& c, torch::Dtype dtype) {
  INFO(describe(c) << (dtype == torch::kFloat64 ? " float64" : " float32"));
  const Inputs base = make_inputs(c, dtype);
  Inputs last = with_grad(base, dtype), full = with_grad(base, dtype);
  const torch::Tensor y_last = run_last(last, c.softplus);
  const torch::Tensor y_full = run_fused(full, c.softplus);
  REQUIRE(y_last.sizes() == c10::IntArrayRef({c.Bsz, c.Dm}));
  // The same operations in the same order produce the last step: equal bits, not just close.
  CHECK(torch::equal(y_last, y_full.select(2, c.L - 1)));
  torch::manual_seed(2);
  const torch::Tensor g = torch::randn_like(y_last);
  y_last.backward(g);
  torch::Tensor g_full = torch::zeros_like(y_full);
  g_full.select(2, c.L - 1).copy_(g);
  y_full.backward(g_full);
  const auto gl = grads(last), gf = grads(full);
  const char* names[] = {"du", "ddelta", "dA", "dB", "dC", "dD", "dz", "ddelta_bias"};
  // Skipping terms that are exactly zero changes no value; the tolerance only covers the sign of
  // zero and FMA contraction differences between the two instantiations.
  const double tol = dtype == torch::kFloat64 ? 1e-12 : 1e-6;
  for (size_t i = 0; i < gl.size(); ++i) {
    if (!gf[i].defined()) continue;
    INFO(names[i]);
    CHECK(mismatch(gl[i], gf[i], tol, tol) == "");
  }
}

}  // namespace

TEST_CASE("selective_scan_last: the last column and the gradients of the full scan, on every CPU path",
          "[models][selective_scan]") {
  using mdqn::ops::cpu::Isa;
  const Isa initial = mdqn::ops::cpu::active_isa();
  int paths = 0;
  for (const char* rows : {"1", "0"})
    for (Isa isa : {Isa::kDefault, Isa::kAvx2}) {
      if (!mdqn::ops::cpu::force_isa(isa)) continue;  // reported by selective_scan_test's ISA case
      setenv("MDQN_SCAN_ROWS", rows, 1);
      INFO("kernel " << mdqn::ops::cpu::isa_name(isa) << ", MDQN_SCAN_ROWS=" << rows);
      ++paths;
      // N = 8, 32, 64 take the row kernels in float32 (unless MDQN_SCAN_ROWS=0); 5 and 33 never do.
      for (int64_t N : {5, 8, 32, 33, 64})
        for (int64_t L : {1, 2, 8, 33})
          for (torch::Dtype dtype : {torch::kFloat32, torch::kFloat64}) {
            Case c;
            c.L = L, c.N = N, c.G = N == 32 ? 2 : 1, c.Dm = 6, c.softplus = L != 2;
            check_last_against_full(c, dtype);
          }
    }
  unsetenv("MDQN_SCAN_ROWS");
  mdqn::ops::cpu::force_isa(initial);
  CHECK(paths >= 2);
}

TEST_CASE("selective_scan_last: every combination of D, z, delta_bias and softplus", "[models][selective_scan]") {
  for (int mask = 0; mask < 16; ++mask)
    for (int64_t N : {16, 7}) {
      Case c;
      c.has_D = mask & 1, c.has_z = mask & 2, c.has_bias = mask & 4, c.softplus = mask & 8;
      c.L = 9, c.N = N, c.G = 2;
      check_last_against_full(c, torch::kFloat32);
    }
}

TEST_CASE("selective_scan_last: (B, L, D)-strided inputs as the Mamba block passes them", "[models][selective_scan]") {
  torch::manual_seed(3);
  const int64_t Bsz = 3, L = 8, Dm = 16, N = 32;
  const torch::Tensor u = torch::randn({Bsz, L, Dm}).transpose(1, 2);
  const torch::Tensor delta = (0.5 * torch::rand({Bsz, L, Dm})).transpose(1, 2);
  const torch::Tensor z = torch::randn({Bsz, L, 2 * Dm}).narrow(2, Dm, Dm).transpose(1, 2);
  const torch::Tensor A = -0.5 * torch::rand({Dm, N});
  const torch::Tensor B = torch::randn({Bsz, L, N}).transpose(1, 2), C = torch::randn({Bsz, L, N}).transpose(1, 2);
  const torch::Tensor D = torch::randn({Dm}), bias = torch::rand({Dm});
  const torch::Tensor full = mdqn::ops::selective_scan(u, delta, A, B, C, D, z, bias, true);
  const torch::Tensor last = mdqn::ops::selective_scan_last(u, delta, A, B, C, D, z, bias, true);
  CHECK(torch::equal(last, full.select(2, L - 1)));
}

TEST_CASE("selective_scan_last: bad input is refused with the argument named", "[models][selective_scan]") {
  const torch::Tensor u = torch::randn({2, 4, 0}), delta = torch::rand({2, 4, 0});
  const torch::Tensor A = -torch::rand({4, 8}), B = torch::randn({2, 8, 0}), C = torch::randn({2, 8, 0});
  CHECK_THROWS_WITH(mdqn::ops::selective_scan_last(u, delta, A, B, C, c10::nullopt, c10::nullopt, c10::nullopt, true),
                    Catch::Contains("at least one time step"));
  const torch::Tensor u3 = torch::randn({2, 4, 3});
  CHECK_THROWS_WITH(mdqn::ops::selective_scan_last(u3, torch::rand({2, 4, 2}), A, torch::randn({2, 8, 3}),
                                                   torch::randn({2, 8, 3}), c10::nullopt, c10::nullopt, c10::nullopt,
                                                   true),
                    Catch::Contains("argument 'delta'"));
}
