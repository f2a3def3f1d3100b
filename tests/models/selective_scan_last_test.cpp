// Tests of ops::selective_scan_last, the last-time-step form the encoders use: the same value as
// the full scan's last column and the same gradients as the full scan with an upstream gradient
// that is zero before the last step, over both CPU kernels (row kernels and generic loops), both
// ISAs, float32 and float64; plus its bad-input errors.
#include "tests/support/catch_torch.h"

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
  for (bool rows : {true, false})
    for (Isa isa : {Isa::kDefault, Isa::kAvx2}) {
      if (!mdqn::ops::cpu::force_isa(isa)) continue;  // reported by selective_scan_test's ISA case
      mdqn::ops::cpu::set_row_kernels(rows);
      INFO("kernel " << mdqn::ops::cpu::isa_name(isa) << ", row kernels " << (rows ? "on" : "off"));
      ++paths;
      // N = 8, 32, 64 take the row kernels in float32 (unless set_row_kernels(false)); 5 and 33 never do.
      for (int64_t N : {5, 8, 32, 33, 64})
        for (int64_t L : {1, 2, 8, 33})
          for (torch::Dtype dtype : {torch::kFloat32, torch::kFloat64}) {
            Case c;
            c.L = L, c.N = N, c.G = N == 32 ? 2 : 1, c.Dm = 6, c.softplus = L != 2;
            check_last_against_full(c, dtype);
          }
    }
  mdqn::ops::cpu::set_row_kernels(true);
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

TEST_CASE("selective_scan: (B, L, D)-strided inputs as the Mamba block passes them, forward and gradients",
          "[models][selective_scan]") {
  // The gradients of u, delta and z come back in their inputs' (B, L, D) memory layout on the CPU;
  // their values must not depend on it. Compared with the same scan on contiguous copies.
  torch::manual_seed(3);
  const int64_t Bsz = 3, L = 8, Dm = 16, N = 32;
  auto leaf = [](const torch::Tensor& t) { return t.detach().clone().set_requires_grad(true); };
  const torch::Tensor xz = leaf(torch::randn({Bsz, L, 2 * Dm})), dl = leaf(0.5 * torch::rand({Bsz, L, Dm}));
  const torch::Tensor bc = leaf(torch::randn({Bsz, L, 2 * N}));
  const torch::Tensor A = -0.5 * torch::rand({Dm, N}), D = torch::randn({Dm}), bias = torch::rand({Dm});
  for (bool last_only : {true, false}) {
    INFO("last_only " << last_only);
    std::vector<torch::Tensor> strided = {xz.narrow(2, 0, Dm).transpose(1, 2), dl.transpose(1, 2),
                                          bc.narrow(2, 0, N).transpose(1, 2), bc.narrow(2, N, N).transpose(1, 2),
                                          xz.narrow(2, Dm, Dm).transpose(1, 2)};
    std::vector<torch::Tensor> dense;
    for (const auto& t : strided) dense.push_back(leaf(t.contiguous()));
    auto run = [&](const std::vector<torch::Tensor>& v) {
      return last_only ? mdqn::ops::selective_scan_last(v[0], v[1], A, v[2], v[3], D, v[4], bias, true)
                       : mdqn::ops::selective_scan(v[0], v[1], A, v[2], v[3], D, v[4], bias, true);
    };
    const torch::Tensor y_s = run(strided), y_d = run(dense);
    CHECK(torch::equal(y_s, y_d));
    const torch::Tensor g = torch::randn_like(y_d);
    y_s.backward(g);
    y_d.backward(g);
    CHECK(torch::equal(xz.grad().narrow(2, 0, Dm).transpose(1, 2), dense[0].grad()));
    CHECK(torch::equal(dl.grad().transpose(1, 2), dense[1].grad()));
    CHECK(torch::equal(bc.grad().narrow(2, 0, N).transpose(1, 2), dense[2].grad()));
    CHECK(torch::equal(bc.grad().narrow(2, N, N).transpose(1, 2), dense[3].grad()));
    CHECK(torch::equal(xz.grad().narrow(2, Dm, Dm).transpose(1, 2), dense[4].grad()));
    for (const auto& t : {xz, dl, bc}) t.mutable_grad() = torch::Tensor();
  }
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
