// Tests of ops::selective_scan: forward and every gradient against the composed-op reference over
// mamba-ssm's test grid, a float64 finite-difference check, edge cases, determinism and bad inputs.
#include "tests/support/catch_torch.h"

#include <string>
#include <vector>

#include "models/ops/selective_scan.h"
#include "models/ops/selective_scan/selective_scan_cpu.h"
#include "models/ops/selective_scan/selective_scan_ref.h"
#include "tests/models/scan_test_inputs.h"
#include "tests/models/tensor_checks.h"

namespace {

using mdqn::testing::mismatch;

using namespace mdqn::testing::scan;

torch::Tensor run_ref(const Inputs& in, bool softplus) {
  return mdqn::ops::selective_scan_ref(in.u, in.delta, in.A, in.B, in.C, opt(in.D), opt(in.z), opt(in.bias), softplus);
}

// Fused float32 against the reference in float64, with mamba-ssm's float32 tolerances.
void check_against_reference(const Case& c) {
  INFO(describe(c));
  const Inputs base = make_inputs(c, torch::kFloat32);
  Inputs fused = with_grad(base, torch::kFloat32), ref = with_grad(base, torch::kFloat64);
  const torch::Tensor out = run_fused(fused, c.softplus);
  const torch::Tensor out_ref = run_ref(ref, c.softplus);
  const double rtol = 6e-4, atol = 2e-3;
  const double rtolw = c.has_z ? std::max(1e-3, rtol) : 1e-3, atolw = c.has_z ? std::max(1e-3, atol) : 1e-3;
  CHECK(mismatch(out, out_ref, rtol, atol) == "");
  torch::manual_seed(1);
  const torch::Tensor g = torch::randn_like(out);
  out.backward(g);
  out_ref.backward(g.to(torch::kFloat64));
  const auto gf = grads(fused), gr = grads(ref);
  const char* names[] = {"du", "ddelta", "dA", "dB", "dC", "dD", "dz", "ddelta_bias"};
  const double rt[] = {2 * rtol, 5 * rtol, rtolw, rtol, rtol, rtolw, rtolw, rtolw};
  const double at[] = {2 * atol, 10 * atol, 5 * atolw, atol, atol, atolw, atolw, atolw};
  for (size_t i = 0; i < gf.size(); ++i) {
    if (!gr[i].defined()) continue;
    INFO(names[i]);
    CHECK(mismatch(gf[i], gr[i], rt[i], at[i]) == "");
  }
}

}  // namespace

TEST_CASE("selective_scan: forward and all gradients match the reference over lengths and state sizes",
          "[models][selective_scan]") {
  for (int64_t L : {1, 2, 10, 127, 128, 129})
    for (int64_t N : {1, 8, 16, 64})
      for (int64_t G : {1, 2}) {
        Case c;
        c.L = L, c.N = N, c.G = G;
        check_against_reference(c);
      }
}

TEST_CASE("selective_scan: every combination of D, z, delta_bias and softplus matches the reference",
          "[models][selective_scan]") {
  for (int mask = 0; mask < 16; ++mask)
    for (int64_t G : {1, 2}) {
      Case c;
      c.has_D = mask & 1, c.has_z = mask & 2, c.has_bias = mask & 4, c.softplus = mask & 8;
      c.G = G, c.L = 37, c.N = 16;
      check_against_reference(c);
    }
}

TEST_CASE("selective_scan: the baseline and the AVX2 kernel both match the reference", "[models][selective_scan]") {
  using mdqn::ops::cpu::Isa;
  const Isa initial = mdqn::ops::cpu::active_isa();
  for (Isa isa : {Isa::kDefault, Isa::kAvx2}) {
    if (!mdqn::ops::cpu::force_isa(isa)) {
      WARN("kernel " << mdqn::ops::cpu::isa_name(isa) << " not available on this CPU / build");
      continue;
    }
    INFO("kernel " << mdqn::ops::cpu::isa_name(isa));
    for (int64_t L : {1, 10, 129})
      for (int64_t N : {1, 16, 33}) {
        Case c;
        c.L = L, c.N = N, c.G = 2, c.softplus = L != 10;
        check_against_reference(c);
      }
  }
  mdqn::ops::cpu::force_isa(initial);
}

TEST_CASE("selective_scan: the register-resident row kernels and the generic loops both match the reference",
          "[models][selective_scan]") {
  // float32 with N = 8..64 in steps of 8 takes the row kernels (selective_scan_cpu_rows.h) unless
  // set_row_kernels(false); both paths, under both ISAs, over every NV they instantiate and the L edges.
  using mdqn::ops::cpu::Isa;
  const Isa initial = mdqn::ops::cpu::active_isa();
  for (bool rows : {true, false})
    for (Isa isa : {Isa::kDefault, Isa::kAvx2}) {
      if (!mdqn::ops::cpu::force_isa(isa)) continue;  // reported by the test above
      mdqn::ops::cpu::set_row_kernels(rows);
      INFO("kernel " << mdqn::ops::cpu::isa_name(isa) << ", row kernels " << (rows ? "on" : "off"));
      for (int64_t N : {8, 16, 24, 32, 40, 48, 56, 64})
        for (int64_t L : {1, 2, 8, 33}) {
          Case c;
          c.L = L, c.N = N, c.G = N == 32 ? 2 : 1, c.Dm = 6;
          check_against_reference(c);
        }
    }
  mdqn::ops::cpu::set_row_kernels(true);
  mdqn::ops::cpu::force_isa(initial);
}

TEST_CASE("selective_scan: a long sequence (L = 2049) matches the reference", "[models][selective_scan]") {
  Case c;
  c.L = 2049, c.N = 16, c.G = 2;
  check_against_reference(c);
}

TEST_CASE("selective_scan: wide channel counts not a multiple of the vector width match the reference",
          "[models][selective_scan]") {
  Case c;
  c.Dm = 13, c.N = 33, c.L = 9, c.Bsz = 3;
  check_against_reference(c);
}

namespace {

// Central finite differences of sum(out * g) with respect to every element of every input, in
// float64, against the hand-written backward (torch.autograd.gradcheck's defaults: eps 1e-6,
// atol 1e-5, rtol 1e-3).
void finite_difference_check(const Case& c) {
  INFO(describe(c));
  Inputs in = with_grad(make_inputs(c, torch::kFloat64), torch::kFloat64);
  const torch::Tensor out = run_fused(in, c.softplus);
  const torch::Tensor g = torch::randn_like(out);
  out.backward(g);
  const auto analytic = grads(in);
  const double eps = 1e-6;
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> leaves = in.all();
  const char* names[] = {"u", "delta", "A", "B", "C", "D", "z", "delta_bias"};
  for (size_t i = 0; i < leaves.size(); ++i) {
    if (!leaves[i].defined()) continue;
    INFO(names[i]);
    torch::Tensor flat = leaves[i].view({-1});
    torch::Tensor numeric = torch::zeros_like(flat);
    for (int64_t k = 0; k < flat.numel(); ++k) {
      const double v = flat[k].item<double>();
      flat[k] = v + eps;
      const double plus = (run_fused(in, c.softplus) * g).sum().item<double>();
      flat[k] = v - eps;
      const double minus = (run_fused(in, c.softplus) * g).sum().item<double>();
      flat[k] = v;
      numeric[k] = (plus - minus) / (2 * eps);
    }
    CHECK(mismatch(analytic[i], numeric.view_as(leaves[i]), 1e-3, 1e-5) == "");
  }
}

}  // namespace

TEST_CASE("selective_scan: float64 gradients agree with central finite differences", "[models][selective_scan]") {
  for (int64_t L : {1, 7, 37})
    for (int64_t G : {1, 2}) {
      Case c;
      c.L = L, c.G = G, c.N = 8;
      finite_difference_check(c);
    }
  Case plain;
  plain.has_D = plain.has_z = plain.has_bias = plain.softplus = false;
  plain.L = 5;
  finite_difference_check(plain);
}

TEST_CASE("selective_scan: softplus identity branch, vanishing and underflowing decays match the reference",
          "[models][selective_scan]") {
  Case c;
  c.L = 12, c.N = 16;
  Inputs base = make_inputs(c, torch::kFloat32);
  SECTION("delta + bias above 20 takes the identity branch") { base.delta = base.delta + 25.0; }
  SECTION("very negative delta: decay -> 1") { base.delta = base.delta - 30.0; }
  SECTION("large |A| dt: decay underflows to 0") { base.A = base.A * 400.0 - 100.0; }
  Inputs fused = with_grad(base, torch::kFloat32), ref = with_grad(base, torch::kFloat64);
  const torch::Tensor out = run_fused(fused, true), out_ref = run_ref(ref, true);
  CHECK(mismatch(out, out_ref, 6e-4, 2e-3) == "");
  CHECK(torch::isfinite(out).all().item<bool>());
  out.sum().backward();
  out_ref.sum().backward();
  const auto gf = grads(fused), gr = grads(ref);
  for (size_t i = 0; i < gf.size(); ++i) {
    INFO("gradient " << i);
    // Relative tolerance scaled as mamba-ssm's tests scale it for dA: gradients here reach O(100).
    CHECK(mismatch(gf[i], gr[i], 1e-3, 1e-2) == "");
  }
}

TEST_CASE("selective_scan: non-contiguous inputs give the same result as contiguous ones",
          "[models][selective_scan]") {
  Case c;
  c.L = 9, c.N = 8, c.G = 2;
  const Inputs base = make_inputs(c, torch::kFloat32);
  Inputs strided = base;
  // Time-major storage viewed back as (Bsz, D, L), and B/C with N as the unit-stride dimension.
  strided.u = base.u.permute({2, 0, 1}).contiguous().permute({1, 2, 0});
  strided.delta = base.delta.transpose(0, 1).contiguous().transpose(0, 1);
  strided.B = base.B.transpose(2, 3).contiguous().transpose(2, 3);
  strided.C = base.C.transpose(2, 3).contiguous().transpose(2, 3);
  strided.A = base.A.t().contiguous().t();
  REQUIRE_FALSE(strided.u.is_contiguous());
  REQUIRE_FALSE(strided.B.is_contiguous());
  CHECK(torch::equal(run_fused(strided, true), run_fused(base, true)));
}

TEST_CASE("selective_scan: the backward is bit-reproducible", "[models][selective_scan]") {
  Case c;
  c.L = 33, c.N = 16, c.G = 2, c.Bsz = 4, c.Dm = 8;
  const Inputs base = make_inputs(c, torch::kFloat32);
  std::vector<torch::Tensor> first;
  for (int rep = 0; rep < 2; ++rep) {
    Inputs in = with_grad(base, torch::kFloat32);
    run_fused(in, true).pow(2).sum().backward();
    const auto g = grads(in);
    if (rep == 0) first = g;
    for (size_t i = 0; i < g.size(); ++i) CHECK(torch::equal(g[i], first[i]));
  }
}

TEST_CASE("selective_scan: without grad mode no autograd node is recorded", "[models][selective_scan]") {
  Inputs in = with_grad(make_inputs(Case{}, torch::kFloat32), torch::kFloat32);
  torch::NoGradGuard no_grad;
  CHECK_FALSE(run_fused(in, true).requires_grad());
}

namespace {
std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const c10::Error& e) {
    return e.what_without_backtrace();
  }
  return "no error";
}
}  // namespace

TEST_CASE("selective_scan: bad inputs raise errors naming the argument and the shapes", "[models][selective_scan]") {
  const Inputs ok = make_inputs(Case{}, torch::kFloat32);  // Bsz 2, D 4, L 10, N 8
  auto call = [](Inputs in) { return [in] { run_fused(in, true); }; };
  using Catch::Matchers::Contains;
  {
    Inputs in = ok;
    in.u = in.u.flatten();
    CHECK_THAT(error_of(call(in)), Contains("'u'") && Contains("(Bsz, D, L)") && Contains("(80,)"));
  }
  {
    Inputs in = ok;
    in.delta = torch::rand({2, 4, 9});
    CHECK_THAT(error_of(call(in)), Contains("'delta'") && Contains("(2, 4, 10)") && Contains("(2, 4, 9)"));
  }
  {
    Inputs in = ok;
    in.u = in.u.to(torch::kInt32);
    CHECK_THAT(error_of(call(in)), Contains("'u'") && Contains("float32 or float64") && Contains("Int"));
  }
  {
    Inputs in = ok;
    in.z = in.z.to(torch::kFloat64);
    CHECK_THAT(error_of(call(in)), Contains("'z'") && Contains("dtype") && Contains("Double"));
  }
  {
    Inputs in = ok;
    in.A = -torch::rand({4, 300});
    CHECK_THAT(error_of(call(in)), Contains("'A'") && Contains("N = 300") && Contains("256"));
  }
  {
    Inputs in = ok;
    in.A = -torch::rand({5, 8});
    CHECK_THAT(error_of(call(in)), Contains("'A'") && Contains("(D, N)") && Contains("(5, 8)"));
  }
  {
    Inputs in = ok;
    in.B = torch::randn({2, 3, 8, 10});
    in.C = torch::randn({2, 3, 8, 10});
    CHECK_THAT(error_of(call(in)), Contains("'B'") && Contains("G = 3") && Contains("D = 4"));
  }
  {
    Inputs in = ok;
    in.C = torch::randn({2, 7, 10});
    CHECK_THAT(error_of(call(in)), Contains("'C'") && Contains("(2, 8, 10)") && Contains("(2, 7, 10)"));
  }
  {
    Inputs in = ok;
    in.D = torch::randn({3});
    CHECK_THAT(error_of(call(in)), Contains("'D'") && Contains("(4,)") && Contains("(3,)"));
  }
  {
    Inputs in = ok;
    in.bias = torch::randn({4, 1});
    CHECK_THAT(error_of(call(in)), Contains("'delta_bias'") && Contains("(4, 1)"));
  }
  {
    Inputs in = ok;
    in.delta = torch::empty({2, 4, 10}, torch::TensorOptions().device(torch::kMeta));
    CHECK_THAT(error_of(call(in)), Contains("'delta'") && Contains("device") && Contains("meta"));
  }
}
