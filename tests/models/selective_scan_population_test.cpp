// Tests of ops::selective_scan_population and selective_scan_population_last: P = 3 members, each
// with its own inputs, in the Mamba block's layouts and others, against classic calls on each
// member's slices (bit for bit on the CPU, output and every gradient); the composed form CUDA runs,
// on the CPU; float64 finite differences; the no-copy gradients; bad inputs; and on a GPU ([cuda])
// the composed form against per-member classic calls.
#include "tests/support/catch_torch.h"

#include <cstdlib>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "models/ops/selective_scan.h"
#include "models/ops/selective_scan/selective_scan_cpu.h"
#include "tests/models/tensor_checks.h"

namespace {

using mdqn::testing::mismatch;

// How the members' inputs lie in memory.
enum class Layout {
  kBlock,       // the Mamba block: u, delta, z permuted views of (P, Bsz, L, D); B, C of (P, Bsz, L, N)
  kContiguous,  // every input contiguous in the op's shapes
  kStrided,     // members not outermost ((Bsz, P, L, D), (Bsz, N, P, L) memory), A as (P, N, D) memory,
                // D and delta_bias views of a flat parameter buffer (the last two copied by the op)
  kExpanded,    // kBlock with C and z broadcast over L (stride 0), as the block's last-step path has them
};

const char* layout_name(Layout l) {
  switch (l) {
    case Layout::kBlock:
      return "block";
    case Layout::kContiguous:
      return "contiguous";
    case Layout::kStrided:
      return "strided";
    default:
      return "expanded";
  }
}

struct PopCase {
  int64_t P = 3, Bsz = 2, Dm = 8, L = 9, N = 16;
  bool has_D = true, has_z = true, has_bias = true, softplus = true;
  Layout layout = Layout::kBlock;
};

std::string describe(const PopCase& c) {
  return "P=" + std::to_string(c.P) + " Bsz=" + std::to_string(c.Bsz) + " D=" + std::to_string(c.Dm) +
         " L=" + std::to_string(c.L) + " N=" + std::to_string(c.N) + " hasD=" + std::to_string(c.has_D) +
         " z=" + std::to_string(c.has_z) + " bias=" + std::to_string(c.has_bias) +
         " softplus=" + std::to_string(c.softplus) + " layout=" + layout_name(c.layout);
}

constexpr int kInputs = 8;  // u, delta, A, B, C, D, z, delta_bias
const char* const kNames[kInputs] = {"u", "delta", "A", "B", "C", "D", "z", "delta_bias"};

// The leaves in their storage layout (each member's own random values, mamba-ssm's distributions);
// undefined for absent optional inputs.
std::vector<torch::Tensor> make_leaves(const PopCase& c, torch::Dtype dtype, torch::Device dev = torch::kCPU) {
  torch::manual_seed(c.L * 1000 + c.N * 10 + static_cast<int>(c.layout));
  const auto o = torch::TensorOptions().dtype(dtype);
  const int64_t P = c.P, Bsz = c.Bsz, Dm = c.Dm, L = c.L, N = c.N;
  std::vector<int64_t> bdl{P, Bsz, Dm, L}, bc{P, Bsz, N, L}, a{P, Dm, N}, pd{P, Dm};
  std::vector<int64_t> bc_last = bc, z_sizes = bdl;
  switch (c.layout) {
    case Layout::kBlock:
      bdl = {P, Bsz, L, Dm}, bc = {P, Bsz, L, N};
      break;
    case Layout::kContiguous:
      break;
    case Layout::kStrided:
      bdl = {Bsz, P, L, Dm}, bc = {Bsz, N, P, L}, a = {P, N, Dm}, pd = {P, Dm + 3};
      break;
    case Layout::kExpanded:
      bdl = {P, Bsz, L, Dm}, bc = {P, Bsz, L, N};
      break;
  }
  bc_last = c.layout == Layout::kExpanded ? std::vector<int64_t>{P, Bsz, N} : bc;
  z_sizes = c.layout == Layout::kExpanded ? std::vector<int64_t>{P, Bsz, Dm} : bdl;
  std::vector<torch::Tensor> t(kInputs);
  t[0] = torch::randn(bdl, o), t[1] = 0.5 * torch::rand(bdl, o), t[2] = -0.5 * torch::rand(a, o);
  t[3] = torch::randn(bc, o), t[4] = torch::randn(bc_last, o);
  if (c.has_D) t[5] = torch::randn(pd, o);
  if (c.has_z) t[6] = torch::randn(z_sizes, o);
  if (c.has_bias) t[7] = 0.5 * torch::rand(pd, o);
  for (auto& x : t)
    if (x.defined()) x = x.to(dev).set_requires_grad(true);
  return t;
}

// The op's arguments in its shapes (u, delta, z (P, Bsz, D, L); A (P, D, N); B, C (P, Bsz, N, L);
// D, delta_bias (P, D)), views of the leaves. Made anew for each forward.
std::vector<torch::Tensor> views(const PopCase& c, const std::vector<torch::Tensor>& t) {
  std::vector<torch::Tensor> v(kInputs);
  const auto bdl = [&](const torch::Tensor& x) {
    if (c.layout == Layout::kContiguous) return x;
    return c.layout == Layout::kStrided ? x.permute({1, 0, 3, 2}) : x.permute({0, 1, 3, 2});
  };
  const auto bc = [&](const torch::Tensor& x) {
    if (c.layout == Layout::kContiguous) return x;
    return c.layout == Layout::kStrided ? x.permute({2, 0, 1, 3}) : x.permute({0, 1, 3, 2});
  };
  const auto pd = [&](const torch::Tensor& x) { return c.layout == Layout::kStrided ? x.narrow(1, 2, c.Dm) : x; };
  const auto over_l = [&](const torch::Tensor& x) {
    std::vector<int64_t> s = x.sizes().vec();
    s.push_back(c.L);
    return x.unsqueeze(3).expand(s);
  };
  const bool expanded = c.layout == Layout::kExpanded;
  v[0] = bdl(t[0]), v[1] = bdl(t[1]);
  v[2] = c.layout == Layout::kStrided ? t[2].transpose(1, 2) : t[2];
  v[3] = bc(t[3]), v[4] = expanded ? over_l(t[4]) : bc(t[4]);
  if (t[5].defined()) v[5] = pd(t[5]);
  if (t[6].defined()) v[6] = expanded ? over_l(t[6]) : bdl(t[6]);
  if (t[7].defined()) v[7] = pd(t[7]);
  return v;
}

c10::optional<torch::Tensor> opt(const torch::Tensor& t) {
  return t.defined() ? c10::optional<torch::Tensor>(t) : c10::nullopt;
}

using ScanFn = torch::Tensor (*)(const torch::Tensor&, const torch::Tensor&, const torch::Tensor&, const torch::Tensor&,
                                 const torch::Tensor&, const c10::optional<torch::Tensor>&,
                                 const c10::optional<torch::Tensor>&, const c10::optional<torch::Tensor>&, bool);

torch::Tensor call(ScanFn fn, const std::vector<torch::Tensor>& v, bool softplus) {
  return fn(v[0], v[1], v[2], v[3], v[4], opt(v[5]), opt(v[6]), opt(v[7]), softplus);
}

torch::Tensor population(const PopCase& c, const std::vector<torch::Tensor>& leaves, bool last) {
  return call(last ? mdqn::ops::selective_scan_population_last : mdqn::ops::selective_scan_population, views(c, leaves),
              c.softplus);
}

// Member p's classic call: the same views with the member axis selected.
torch::Tensor member(const PopCase& c, const std::vector<torch::Tensor>& leaves, int64_t p, bool last) {
  std::vector<torch::Tensor> v = views(c, leaves);
  for (auto& x : v)
    if (x.defined()) x = x.select(0, p);
  return call(last ? mdqn::ops::selective_scan_last : mdqn::ops::selective_scan, v, c.softplus);
}

// Gradients of sum(y * g) with respect to every defined leaf (undefined for absent ones).
std::vector<torch::Tensor> leaf_grads(const torch::Tensor& y, const torch::Tensor& g,
                                      const std::vector<torch::Tensor>& leaves) {
  std::vector<torch::Tensor> defined;
  for (const auto& t : leaves)
    if (t.defined()) defined.push_back(t);
  const auto got = torch::autograd::grad({y}, defined, {g}, /*retain_graph=*/false, false, /*allow_unused=*/true);
  std::vector<torch::Tensor> out(kInputs);
  for (size_t i = 0, k = 0; i < leaves.size(); ++i)
    if (leaves[i].defined()) out[i] = got[k].defined() ? got[k] : torch::zeros_like(leaves[i]), ++k;
  return out;
}

// The population's output and gradients, and the same from P classic calls: the members' outputs
// stacked, their gradients (each zero outside its member's slices) summed, which adds only zeros.
struct Compared {
  torch::Tensor y, y_ref;
  std::vector<torch::Tensor> grads, grads_ref;
};

Compared run_both(const PopCase& c, torch::Dtype dtype, bool last, torch::Device dev = torch::kCPU) {
  const std::vector<torch::Tensor> leaves = make_leaves(c, dtype, dev);
  Compared r;
  r.y = population(c, leaves, last);
  const torch::Tensor g = torch::randn(r.y.sizes(), r.y.options());
  r.grads = leaf_grads(r.y, g, leaves);
  std::vector<torch::Tensor> ys;
  r.grads_ref.assign(kInputs, torch::Tensor());
  for (int64_t p = 0; p < c.P; ++p) {
    const torch::Tensor y = member(c, leaves, p, last);
    ys.push_back(y.detach());
    const auto gp = leaf_grads(y, g.select(0, p), leaves);
    for (int i = 0; i < kInputs; ++i)
      if (gp[i].defined()) r.grads_ref[i] = p == 0 ? gp[i] : r.grads_ref[i] + gp[i];
  }
  r.y_ref = torch::stack(ys);
  return r;
}

void check_bitwise(const PopCase& c, torch::Dtype dtype, bool last) {
  INFO(describe(c) << (dtype == torch::kFloat64 ? " float64" : " float32") << (last ? " last" : " full"));
  const Compared r = run_both(c, dtype, last);
  CHECK(r.y.sizes() == r.y_ref.sizes());
  CHECK(torch::equal(r.y, r.y_ref));
  for (int i = 0; i < kInputs; ++i) {
    if (!r.grads[i].defined()) continue;
    INFO("d" << kNames[i]);
    CHECK(torch::equal(r.grads[i], r.grads_ref[i]));
  }
}

}  // namespace

TEST_CASE("selective_scan_population: P members equal P classic calls bit for bit, output and every gradient",
          "[models][selective_scan][population]") {
  // N = 16 in float32 takes the row kernels, N = 5 the generic loops; L = 1 is a single step.
  const std::pair<int64_t, int64_t> shapes[] = {{9, 16}, {9, 5}, {1, 8}};
  for (torch::Dtype dtype : {torch::kFloat32, torch::kFloat64})
    for (bool last : {false, true})
      for (Layout layout : {Layout::kBlock, Layout::kContiguous, Layout::kStrided, Layout::kExpanded})
        for (const auto& [L, N] : shapes)
          for (int mask = 0; mask < 16; ++mask) {
            PopCase c;
            c.L = L, c.N = N, c.layout = layout;
            c.has_D = mask & 1, c.has_z = mask & 2, c.has_bias = mask & 4, c.softplus = mask & 8;
            check_bitwise(c, dtype, last);
          }
}

TEST_CASE("selective_scan_population: bit for bit on both ISAs and both CPU paths, at an RL-like shape",
          "[models][selective_scan][population]") {
  using mdqn::ops::cpu::Isa;
  const Isa initial = mdqn::ops::cpu::active_isa();
  for (bool rows : {true, false})
    for (Isa isa : {Isa::kDefault, Isa::kAvx2}) {
      if (!mdqn::ops::cpu::force_isa(isa)) continue;  // selective_scan_test.cpp reports it
      mdqn::ops::cpu::set_row_kernels(rows);
      INFO("kernel " << mdqn::ops::cpu::isa_name(isa) << ", row kernels " << (rows ? "on" : "off"));
      PopCase c;
      c.Bsz = 4, c.Dm = 24, c.L = 8, c.N = 32;
      for (bool last : {false, true}) check_bitwise(c, torch::kFloat32, last);
    }
  mdqn::ops::cpu::set_row_kernels(true);
  mdqn::ops::cpu::force_isa(initial);
}

TEST_CASE("selective_scan_population: one member is the classic op on its slices",
          "[models][selective_scan][population]") {
  PopCase c;
  c.P = 1;
  for (Layout layout : {Layout::kBlock, Layout::kStrided})
    for (bool last : {false, true}) {
      c.layout = layout;
      check_bitwise(c, torch::kFloat32, last);
    }
}

TEST_CASE("selective_scan_population: the composed form (the CUDA path) equals the native CPU form",
          "[models][selective_scan][population]") {
  // The same kernels on the same values: only the layout of u, delta, z (regrouped copies) differs.
  for (torch::Dtype dtype : {torch::kFloat32, torch::kFloat64})
    for (bool last : {false, true})
      for (Layout layout : {Layout::kBlock, Layout::kStrided, Layout::kExpanded}) {
        PopCase c;
        c.layout = layout;
        INFO(describe(c) << " dtype=" << dtype << " last=" << last);
        const auto leaves = make_leaves(c, dtype);
        const torch::Tensor y = population(c, leaves, last);
        const auto v = views(c, leaves);
        const torch::Tensor yc = mdqn::ops::detail::selective_scan_population_composed(
            v[0], v[1], v[2], v[3], v[4], opt(v[5]), opt(v[6]), opt(v[7]), c.softplus, last);
        CHECK(torch::equal(y, yc));
        const torch::Tensor g = torch::randn(y.sizes(), y.options());
        const auto gn = leaf_grads(y, g, leaves), gc = leaf_grads(yc, g, leaves);
        for (int i = 0; i < kInputs; ++i) {
          INFO("d" << kNames[i]);
          CHECK(torch::equal(gn[i], gc[i]));
        }
      }
}

namespace {

// Central finite differences of sum(y * g) with respect to every element of every leaf, in float64,
// against the op's backward (torch.autograd.gradcheck's defaults: eps 1e-6, atol 1e-5, rtol 1e-3).
void finite_difference_check(const PopCase& c, bool last) {
  INFO(describe(c) << (last ? " last" : " full"));
  const std::vector<torch::Tensor> leaves = make_leaves(c, torch::kFloat64);
  const torch::Tensor y = population(c, leaves, last);
  const torch::Tensor g = torch::randn(y.sizes(), y.options());
  const auto analytic = leaf_grads(y, g, leaves);
  const double eps = 1e-6;
  torch::NoGradGuard no_grad;
  for (int i = 0; i < kInputs; ++i) {
    if (!leaves[i].defined()) continue;
    INFO(kNames[i]);
    torch::Tensor flat = leaves[i].view({-1});
    torch::Tensor numeric = torch::zeros_like(flat);
    for (int64_t k = 0; k < flat.numel(); ++k) {
      const double x = flat[k].item<double>();
      flat[k] = x + eps;
      const double plus = (population(c, leaves, last) * g).sum().item<double>();
      flat[k] = x - eps;
      const double minus = (population(c, leaves, last) * g).sum().item<double>();
      flat[k] = x;
      numeric[k] = (plus - minus) / (2 * eps);
    }
    CHECK(mismatch(analytic[i], numeric.view_as(leaves[i]), 1e-3, 1e-5) == "");
  }
}

}  // namespace

TEST_CASE("selective_scan_population: float64 gradients agree with central finite differences",
          "[models][selective_scan][population]") {
  PopCase c;
  c.P = 2, c.Bsz = 2, c.Dm = 3, c.L = 5, c.N = 4;
  for (Layout layout : {Layout::kBlock, Layout::kStrided})
    for (bool last : {false, true}) {
      c.layout = layout;
      finite_difference_check(c, last);
    }
}

TEST_CASE("selective_scan_population: the backward's gradients become the leaves' .grad without a copy",
          "[models][selective_scan][population]") {
  // As in selective_scan_autograd_test.cpp: AccumulateGrad takes a gradient as .grad without a copy
  // only when its strides match the leaf's. With contiguous leaves du, ddelta, dz, dA, dD and
  // ddelta_bias come from the backward's one GradPool allocation in the leaves' own strides. dB and
  // dC are (P, Bsz, N, L) views of the kernels' (Bsz, P, N, L) output, so contiguous B and C leaves
  // get a copy; in the block B and C are views of x_proj's output, whose backward copies anyway.
  PopCase c;
  c.layout = Layout::kContiguous;
  const std::vector<torch::Tensor> t = make_leaves(c, torch::kFloat32);
  const torch::Tensor y = population(c, t, false);
  y.backward(torch::ones_like(y));
  const torch::Tensor& du = t[0].grad();
  REQUIRE(du.defined());
  for (int i : {0, 1, 2, 5, 6, 7}) {
    INFO(kNames[i]);
    REQUIRE(t[i].grad().defined());
    CHECK(t[i].grad().strides() == t[i].strides());
    CHECK(t[i].grad().is_alias_of(du));
  }
  for (int i : {3, 4}) CHECK(t[i].grad().sizes() == t[i].sizes());
  // In the block's layout du, ddelta and dz are (P, Bsz, L, D) memory, the leaves' own.
  c.layout = Layout::kBlock;
  const std::vector<torch::Tensor> b = make_leaves(c, torch::kFloat32);
  const torch::Tensor yb = population(c, b, false);
  // u, delta and z reach the op's node as the block's permuted views, not as copies.
  REQUIRE(yb.grad_fn()->name() == "mdqn::ops::SelectiveScanBackward");
  for (int i : {0, 1, 6}) {
    INFO(kNames[i]);
    CHECK(yb.grad_fn()->next_edge(i).function->name() == "PermuteBackward0");
  }
  yb.backward(torch::ones_like(yb));
  for (int i : {0, 1, 6}) {
    INFO(kNames[i]);
    CHECK(b[i].grad().strides() == b[i].strides());
  }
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

TEST_CASE("selective_scan_population: bad inputs raise errors naming the argument and the population shape",
          "[models][selective_scan][population]") {
  PopCase c;  // P 3, Bsz 2, D 8, L 9, N 16
  c.layout = Layout::kContiguous;
  const std::vector<torch::Tensor> ok = make_leaves(c, torch::kFloat32);
  using Catch::Matchers::Contains;
  const auto with = [&](int i, const torch::Tensor& x) {
    std::vector<torch::Tensor> v = ok;
    v[i] = x;
    return [v, &c] { call(mdqn::ops::selective_scan_population, v, c.softplus); };
  };
  CHECK_THAT(error_of(with(2, -torch::rand({3, 9, 16}))),
             Contains("selective_scan_population: argument 'A' must have shape (P, D, N) = (3, 8, N), got (3, 9, 16)"));
  CHECK_THAT(error_of(with(2, -torch::rand({8, 16}))), Contains("'A'") && Contains("(P, D, N) = (3, 8, N)"));
  CHECK_THAT(error_of(with(2, -torch::rand({3, 8, 300}))), Contains("'A'") && Contains("N = 300"));
  CHECK_THAT(error_of(with(3, torch::randn({3, 2, 15, 9}))),
             Contains("'B'") && Contains("(P, Bsz, N, L) = (3, 2, 16, 9)") && Contains("(3, 2, 15, 9)"));
  CHECK_THAT(error_of(with(3, torch::randn({2, 16, 9}))), Contains("'B'") && Contains("(P, Bsz, N, L)"));
  CHECK_THAT(error_of(with(4, torch::randn({2, 3, 16, 9}))), Contains("'C'") && Contains("(3, 2, 16, 9)"));
  CHECK_THAT(error_of(with(5, torch::randn({24}))),
             Contains("'D'") && Contains("(P, D) = (3, 8)") && Contains("(24,)"));
  CHECK_THAT(error_of(with(7, torch::randn({3, 7}))), Contains("'delta_bias'") && Contains("(P, D) = (3, 8)"));
  CHECK_THAT(error_of(with(6, torch::randn({3, 2, 9, 8}))), Contains("'z'") && Contains("(P, Bsz, D, L)"));
  CHECK_THAT(error_of(with(1, torch::rand({3, 2, 8, 10}))), Contains("'delta'") && Contains("(3, 2, 8, 9)"));
  CHECK_THAT(error_of(with(0, torch::randn({2, 8, 9}))), Contains("'u'") && Contains("(P, Bsz, D, L)"));
  CHECK_THAT(error_of(with(5, torch::randn({3, 8}, torch::kFloat64))), Contains("'D'") && Contains("dtype"));
  const std::vector<torch::Tensor> empty = {
      torch::randn({3, 2, 8, 0}),  torch::rand({3, 2, 8, 0}), ok[2],           torch::randn({3, 2, 16, 0}),
      torch::randn({3, 2, 16, 0}), torch::Tensor(),           torch::Tensor(), torch::Tensor()};
  CHECK_THAT(error_of([&] { call(mdqn::ops::selective_scan_population_last, empty, true); }),
             Contains("selective_scan_population_last") && Contains("L >= 1"));
}

TEST_CASE("selective_scan_population cuda: P members equal P classic calls on the GPU",
          "[models][selective_scan][population][cuda]") {
  if (!torch::cuda::is_available()) {
    WARN("no CUDA device: [cuda] selective_scan_population checks skipped");
    return;
  }
  // The composed form (the classic kernels over P*D channels in P groups) against per-member calls,
  // both on the GPU in float32, with the [cuda] cases' float32 tolerances.
  for (Layout layout : {Layout::kBlock, Layout::kStrided})
    for (bool last : {false, true}) {
      PopCase c;
      c.layout = layout, c.Dm = 64, c.L = 40, c.N = 16;
      INFO(describe(c) << (last ? " last" : " full"));
      const Compared r = run_both(c, torch::kFloat32, last, torch::kCUDA);
      CHECK(mismatch(r.y.cpu(), r.y_ref.cpu(), 6e-4, 2e-3) == "");
      // du, ddelta, dA, dB, dC, dD, dz, ddelta_bias
      const double rt[] = {1.2e-3, 3e-3, 1e-3, 6e-4, 6e-4, 1e-3, 1e-3, 1e-3};
      const double at[] = {4e-3, 2e-2, 1e-2, 2e-3, 2e-3, 2e-3, 2e-3, 2e-3};
      for (int i = 0; i < kInputs; ++i) {
        INFO("d" << kNames[i]);
        CHECK(mismatch(r.grads[i].cpu(), r.grads_ref[i].cpu(), rt[i], at[i]) == "");
      }
    }
}
