// [cuda] tests of ops::selective_scan on a GPU: the float32 CUDA kernels against the CPU op run in
// float64 on the same (float32-rounded) inputs, forward and every gradient, over the spec §7 grid,
// the official chunk-boundary lengths, every state-size mapping, grouped B/C, RL shapes, strided
// inputs and edge values; bit-identical repeated backward; CPU/CUDA mixes rejected by name.
// Compiled only when MDQN_HAS_CUDA_OPS; each case returns with a WARN when no CUDA device is present.
#include "tests/support/catch_torch.h"

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "models/ops/selective_scan.h"
#include "models/ops/selective_scan/selective_scan_cuda.h"
#include "tests/models/tensor_checks.h"

namespace {

using mdqn::testing::mismatch;

struct Shape {
  int64_t Bsz = 2, Dm = 4, L = 128, N = 8, G = 1;
  bool has_D = true, has_z = true, has_bias = true, softplus = true;
};

std::string describe(const Shape& s) {
  return "Bsz=" + std::to_string(s.Bsz) + " D=" + std::to_string(s.Dm) + " L=" + std::to_string(s.L) +
         " N=" + std::to_string(s.N) + " G=" + std::to_string(s.G) + " hasD=" + std::to_string(s.has_D) +
         " z=" + std::to_string(s.has_z) + " bias=" + std::to_string(s.has_bias) +
         " softplus=" + std::to_string(s.softplus);
}

// Inputs as in mamba-ssm's test_selective_scan (A = -0.5 U, delta = 0.5 U, bias = 0.5 U, rest N(0,1)),
// float32 on the CPU, drawn from a fresh seed per case.
std::vector<torch::Tensor> make_inputs(const Shape& s, uint64_t seed) {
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

c10::optional<torch::Tensor> opt(const torch::Tensor& t) {
  return t.defined() ? c10::optional<torch::Tensor>(t) : c10::nullopt;
}

// Leaf copies of `in` on `device` in `dtype`, requiring grad.
std::vector<torch::Tensor> leaves(const std::vector<torch::Tensor>& in, torch::Device device, torch::Dtype dtype) {
  std::vector<torch::Tensor> out;
  for (const auto& t : in)
    out.push_back(t.defined() ? t.to(device, dtype).detach().requires_grad_(true) : torch::Tensor());
  return out;
}

// Output and the gradients of the 8 inputs (undefined where the input is absent) for upstream g.
std::vector<torch::Tensor> run(const std::vector<torch::Tensor>& x, const torch::Tensor& g, bool softplus) {
  torch::Tensor out =
      mdqn::ops::selective_scan(x[0], x[1], x[2], x[3], x[4], opt(x[5]), opt(x[6]), opt(x[7]), softplus);
  out.backward(g);
  std::vector<torch::Tensor> r = {out.detach()};
  for (const auto& t : x) r.push_back(t.defined() ? t.grad() : torch::Tensor());
  return r;
}

bool have_cuda() {
  if (torch::cuda::is_available()) return true;
  WARN("no CUDA device: [cuda] selective_scan checks skipped");
  return false;
}

// CUDA float32 vs CPU float64 with mamba-ssm's float32 tolerances (spec §7.2); `scale` widens all.
void check_against_cpu(const Shape& s, uint64_t seed, double scale = 1.0,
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

}  // namespace

TEST_CASE("selective_scan cuda: the official float32 grid (L 128..4096, G 1 and 2) matches the CPU op",
          "[models][selective_scan][cuda]") {
  if (!have_cuda()) return;
  uint64_t seed = 100;
  for (int64_t L : {128, 256, 512, 1024, 2048, 4096})
    for (int64_t G : {1, 2}) {
      Shape s;
      s.L = L, s.G = G;
      check_against_cpu(s, seed++);
    }
}

TEST_CASE("selective_scan cuda: chunk-boundary and odd lengths match the CPU op", "[models][selective_scan][cuda]") {
  if (!have_cuda()) return;
  uint64_t seed = 200;
  for (int64_t L : {1, 2, 3, 7, 8, 9, 15, 16, 17, 32, 64, 372, 784, 1134, 2047, 2048, 2049, 4097}) {
    Shape s;
    s.L = L, s.G = L % 2 ? 2 : 1;
    check_against_cpu(s, seed++);
  }
}

TEST_CASE("selective_scan cuda: every state-size mapping (lanes x states per lane) matches the CPU op",
          "[models][selective_scan][cuda]") {
  if (!have_cuda()) return;
  uint64_t seed = 300;
  for (int64_t N : {1, 2, 3, 4, 8, 16, 24, 32, 33, 64, 100, 128, 200, 256})
    for (int64_t L : {10, 37}) {
      Shape s;
      s.N = N, s.L = L, s.Dm = 6, s.G = 2;
      check_against_cpu(s, seed++);
    }
}

TEST_CASE("selective_scan cuda: every combination of D, z, delta_bias and softplus matches the CPU op",
          "[models][selective_scan][cuda]") {
  if (!have_cuda()) return;
  uint64_t seed = 400;
  for (int mask = 0; mask < 16; ++mask) {
    Shape s;
    s.L = 50, s.N = 16;
    s.has_D = mask & 1, s.has_z = mask & 2, s.has_bias = mask & 4, s.softplus = mask & 8;
    check_against_cpu(s, seed++);
  }
}

TEST_CASE("selective_scan cuda: RL shapes and wide grouped channels match the CPU op",
          "[models][selective_scan][cuda]") {
  if (!have_cuda()) return;
  const Shape shapes[] = {
      {64, 256, 8, 32, 1},   // the RL shape of issue 8
      {64, 128, 10, 16, 1},  // spec §6.3
      {4, 300, 33, 16, 3},   // channels not a multiple of a block's rows, three groups
      {3, 1000, 70, 8, 4},   // many blocks per group: the dB/dC reduction over blocks
      {2, 96, 600, 64, 2},   // two states per lane, long enough for many checkpoints
  };
  uint64_t seed = 500;
  for (const Shape& s : shapes) check_against_cpu(s, seed++);
}

TEST_CASE("selective_scan cuda: strided inputs and edge values match the CPU op", "[models][selective_scan][cuda]") {
  if (!have_cuda()) return;
  Shape s;
  s.Bsz = 3, s.Dm = 8, s.L = 40, s.N = 16, s.G = 2;
  SECTION("u, delta and z laid out (D, Bsz, L) as the Mamba block passes them; B, C time-strided") {
    auto in = make_inputs(s, 600);
    for (int i : {0, 1, 6}) in[i] = in[i].transpose(0, 1).contiguous().transpose(0, 1);
    for (int i : {3, 4}) in[i] = torch::cat({in[i], in[i]}, -1).narrow(-1, 1, s.L);  // odd offset, no 16-byte loads
    check_against_cpu(s, 600, 1.0, &in);
  }
  SECTION("delta + bias above 20: the softplus identity branch") {
    auto in = make_inputs(s, 601);
    in[1] = in[1] + 25.0;
    in[2] = in[2] * 0.01;
    check_against_cpu(s, 601, 1.0, &in);
  }
  SECTION("very negative delta: decay -> 1") {
    auto in = make_inputs(s, 602);
    in[1] = in[1] - 30.0;
    check_against_cpu(s, 602, 1.0, &in);
  }
  SECTION("large |A| dt: decay underflows to 0") {
    auto in = make_inputs(s, 603);
    in[2] = in[2] * 400.0 - 100.0;
    check_against_cpu(s, 603, 1.0, &in);
  }
}

TEST_CASE("selective_scan cuda: two backward passes give bit-identical gradients", "[models][selective_scan][cuda]") {
  if (!have_cuda()) return;
  const Shape s{8, 512, 300, 16, 2};
  const auto in = make_inputs(s, 700);
  const torch::Tensor g = torch::randn({s.Bsz, s.Dm, s.L}).to(torch::kCUDA);
  const auto a = run(leaves(in, torch::kCUDA, torch::kFloat32), g, true);
  const auto b = run(leaves(in, torch::kCUDA, torch::kFloat32), g, true);
  for (size_t i = 0; i < a.size(); ++i) {
    INFO("output " << i);
    if (a[i].defined()) CHECK(torch::equal(a[i], b[i]));
  }
}

TEST_CASE("selective_scan cuda: CPU/CUDA mixes and float64 on CUDA raise errors naming the argument",
          "[models][selective_scan][cuda]") {
  if (!have_cuda()) return;
  const Shape s;
  const auto in = make_inputs(s, 800);
  std::vector<torch::Tensor> x;
  for (const auto& t : in) x.push_back(t.defined() ? t.to(torch::kCUDA) : t);
  auto call = [](const std::vector<torch::Tensor>& v) {
    return mdqn::ops::selective_scan(v[0], v[1], v[2], v[3], v[4], opt(v[5]), opt(v[6]), opt(v[7]), true);
  };
  for (int i : {1, 2, 3, 4, 5, 6, 7}) {
    const char* names[] = {"u", "delta", "A", "B", "C", "D", "z", "delta_bias"};
    auto mixed = x;
    mixed[i] = in[i];  // this one stays on the CPU
    INFO(names[i]);
    CHECK_THROWS_WITH(call(mixed), Catch::Contains(std::string("'") + names[i] + "'") && Catch::Contains("device"));
  }
  std::vector<torch::Tensor> dbl;
  for (const auto& t : x) dbl.push_back(t.defined() ? t.to(torch::kFloat64) : t);
  CHECK_THROWS_WITH(call(dbl), Catch::Contains("float32") && Catch::Contains("'u'"));
}

TEST_CASE("selective_scan cuda: the no-grad forward equals the autograd forward",
          "[models][selective_scan][cuda]") {
  if (!have_cuda()) return;
  const Shape s{16, 64, 200, 16, 1};
  const auto in = make_inputs(s, 900);
  std::vector<torch::Tensor> x;
  for (const auto& t : in) x.push_back(t.defined() ? t.to(torch::kCUDA) : t);
  torch::Tensor plain;
  {
    torch::NoGradGuard no_grad;
    plain = mdqn::ops::selective_scan(x[0], x[1], x[2], x[3], x[4], opt(x[5]), opt(x[6]), opt(x[7]), true);
  }
  const auto graded = run(leaves(in, torch::kCUDA, torch::kFloat32), torch::ones({s.Bsz, s.Dm, s.L}).cuda(), true);
  CHECK(torch::equal(plain, graded[0]));
}

namespace {
// Forces the forward onto one kernel for a scope (MDQN_SCAN_FWD, read by the launcher per call).
struct ForceFwdKernel {
  explicit ForceFwdKernel(const char* k) { setenv("MDQN_SCAN_FWD", k, 1); }
  ~ForceFwdKernel() { unsetenv("MDQN_SCAN_FWD"); }
};

// Runs fn once per long-sequence forward: each mapping of the chunked kernel (MDQN_SCAN_CK_VARIANT
// 0 .. kChunkedFwdVariants - 1) and the rows kernel (selective_scan_rows.cuh) with one and two threads
// per row, with and without its FMA-pipe exp2, each forced through MDQN_SCAN_FWD.
template <typename F>
void for_each_long_fwd(F&& fn) {
  for (int v = 0; v < mdqn::ops::cuda::kChunkedFwdVariants; ++v) {
    INFO("chunked variant " << v);
    const ForceFwdKernel force("chunked");
    setenv("MDQN_SCAN_CK_VARIANT", std::to_string(v).c_str(), 1);
    fn();
  }
  unsetenv("MDQN_SCAN_CK_VARIANT");
  const ForceFwdKernel force("rows");
  for (const char* split : {"1", "2"})
    for (const char* poly : {"0", "1"}) {  // all decays on the SFU; some on the FMA-pipe exp2
      INFO("rows kernel, MDQN_SCAN_RW_SPLIT=" << split << " MDQN_SCAN_RW_POLY=" << poly);
      setenv("MDQN_SCAN_RW_SPLIT", split, 1);
      setenv("MDQN_SCAN_RW_POLY", poly, 1);
      fn();
    }
  unsetenv("MDQN_SCAN_RW_POLY");
  unsetenv("MDQN_SCAN_RW_SPLIT");
}
}  // namespace

TEST_CASE("selective_scan cuda: the chunked long-sequence forward and the rows forward match the CPU op at their "
          "boundaries, forced at every length", "[models][selective_scan][cuda]") {
  if (!have_cuda()) return;
  uint64_t seed = 1000;
  SECTION("lengths around its 64-step scans, 128-step tiles and 2048") {
    // D = 70: a block holds 64 channels (both kernels), so the second block of each group is ragged;
    // N 5 and 16 run the rows kernel's 8- and 16-state instances.
    for (int64_t L : {1, 5, 63, 64, 65, 127, 128, 129, 255, 256, 257, 2047, 2048, 2049, 4097}) {
      Shape s;
      s.Dm = 70, s.L = L, s.N = L % 2 ? 5 : 16, s.G = L % 3 ? 1 : 2;
      for_each_long_fwd([&] { check_against_cpu(s, seed++); });
    }
  }
  SECTION("every combination of D, z, delta_bias and softplus; N 1 and 16 (the rows kernel's 4 and 16)") {
    for (int mask = 0; mask < 16; ++mask) {
      Shape s;
      s.L = 300, s.N = mask % 2 ? 1 : 16, s.Dm = 8;
      s.has_D = mask & 1, s.has_z = mask & 2, s.has_bias = mask & 4, s.softplus = mask & 8;
      for_each_long_fwd([&] { check_against_cpu(s, seed++); });
    }
  }
  SECTION("strided inputs and edge values") {
    Shape s;
    s.Bsz = 3, s.Dm = 8, s.L = 301, s.N = 16, s.G = 2;
    auto in = make_inputs(s, 1100);
    for (int i : {0, 1, 6}) in[i] = in[i].transpose(0, 1).contiguous().transpose(0, 1);
    for (int i : {3, 4}) in[i] = torch::cat({in[i], in[i]}, -1).narrow(-1, 1, s.L);  // no 16-byte loads
    for_each_long_fwd([&] { check_against_cpu(s, 1100, 1.0, &in); });
    auto big = make_inputs(s, 1101);
    big[1] = big[1] + 25.0, big[2] = big[2] * 0.01;  // softplus identity branch
    // dt ~ 25 over 301 steps makes dA a sum of large terms with cancellation; the (unchanged)
    // backward kernel's float32 dA lands 0.25% off the float64 one there (seen on H100), so this
    // case widens the tolerances; out, the chunked forward's own output, meets them at scale 1.
    for_each_long_fwd([&] { check_against_cpu(s, 1101, 4.0, &big); });
    auto neg = make_inputs(s, 1102);
    neg[1] = neg[1] - 30.0;  // softplus series branch, decay -> 1
    for_each_long_fwd([&] { check_against_cpu(s, 1102, 1.0, &neg); });
    auto mid = make_inputs(s, 1103);
    mid[1] = mid[1] * 8.0 - 7.0;  // both sides of the series' -5 switch
    for_each_long_fwd([&] { check_against_cpu(s, 1103, 1.0, &mid); });
    auto under = make_inputs(s, 1104);
    under[2] = under[2] * 400.0 - 100.0;  // decay underflows to 0
    for_each_long_fwd([&] { check_against_cpu(s, 1104, 1.0, &under); });
  }
}

TEST_CASE("selective_scan cuda: the forward kernel chosen by shape", "[models][selective_scan][cuda]") {
  using mdqn::ops::cuda::FwdKernel;
  using mdqn::ops::cuda::fwd_kernel_for;
  mdqn::ops::SelectiveScanParams p;
  p.batch = 16, p.dim = 2048, p.seqlen = 4096, p.dstate = 16;
  // 32768 rows: ~2 warps per SM sub-partition (the rows kernel, once enabled by default)
  CHECK(fwd_kernel_for(p, 132) == (mdqn::ops::cuda::kRowsFwdByDefault ? FwdKernel::kRows : FwdKernel::kChunked));
  p.batch = 4, p.dim = 256;
  CHECK(fwd_kernel_for(p, 132) == FwdKernel::kChunked);  // 1024 rows would leave most SMs idle
  p.seqlen = 8;
  CHECK(fwd_kernel_for(p, 132) == FwdKernel::kSequential);  // the RL regime
  p.batch = 16, p.dim = 2048, p.seqlen = 4096, p.dstate = 32;
  CHECK(fwd_kernel_for(p, 132) == FwdKernel::kSequential);  // N > 16: only the sequential kernel
  p.dstate = 16;
  {
    const ForceFwdKernel force("chunked");
    CHECK(fwd_kernel_for(p, 132) == FwdKernel::kChunked);
  }
  // A misspelt knob is an error naming it, not a silent fall back to the default kernel.
  {
    const ForceFwdKernel bogus("chunky");
    CHECK_THROWS_WITH(fwd_kernel_for(p, 132), Catch::Matchers::Contains("MDQN_SCAN_FWD") &&
                                                  Catch::Matchers::Contains("'chunky'"));
  }
  if (!have_cuda()) return;
  Shape s;
  s.L = 64;
  const auto in = leaves(make_inputs(s, 7), torch::kCUDA, torch::kFloat32);
  // One past the last mapping, a negative number, trailing characters, and a non-boolean.
  const std::string past_last = "MDQN_SCAN_CK_VARIANT=" + std::to_string(mdqn::ops::cuda::kChunkedFwdVariants);
  for (const std::string& kv : {past_last, std::string("MDQN_SCAN_CK_VARIANT=-1"), std::string("MDQN_SCAN_CK_VARIANT=8x"),
                                std::string("MDQN_SCAN_RW_POLY=yes"), std::string("MDQN_SCAN_RW_SPLIT=3")}) {
    const std::string name = kv.substr(0, kv.find('='));
    setenv(name.c_str(), kv.substr(kv.find('=') + 1).c_str(), 1);
    const ForceFwdKernel force(name.rfind("MDQN_SCAN_RW_", 0) == 0 ? "rows" : "chunked");
    CHECK_THROWS_WITH(run(in, torch::ones({s.Bsz, s.Dm, s.L}, torch::kCUDA), s.softplus),
                      Catch::Matchers::Contains(name));
    unsetenv(name.c_str());
  }
}

TEST_CASE("selective_scan cuda: the chunked, rows and sequential forwards agree on the large-shape pattern",
          "[models][selective_scan][cuda]") {
  if (!have_cuda()) return;
  // Wide enough for many blocks per batch row, long enough for many tiles; a CPU float64 reference
  // at this size would be slow, so the two CUDA kernels are compared with each other.
  const Shape s{4, 256, 4096, 16, 1};
  const auto in = make_inputs(s, 1200);
  std::vector<torch::Tensor> x;
  for (const auto& t : in) x.push_back(t.defined() ? t.to(torch::kCUDA) : t);
  torch::NoGradGuard no_grad;
  const auto call = [&] {
    return mdqn::ops::selective_scan(x[0], x[1], x[2], x[3], x[4], opt(x[5]), opt(x[6]), opt(x[7]), true).cpu();
  };
  torch::Tensor seq;
  {
    const ForceFwdKernel f("seq");
    seq = call();
  }
  for_each_long_fwd([&] { CHECK(mismatch(call().to(torch::kFloat64), seq.to(torch::kFloat64), 6e-4, 2e-3) == ""); });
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
