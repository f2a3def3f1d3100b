// [cuda] tests of ops::selective_scan on a GPU: the float32 CUDA kernels against the CPU op run in
// float64 on the same (float32-rounded) inputs, forward and every gradient, over mamba-ssm's test grid,
// the official chunk-boundary lengths, every state-size mapping, grouped B/C, RL shapes, strided
// inputs and edge values; bit-identical repeated backward; CPU/CUDA mixes rejected by name. The
// long-sequence forwards, one by one: selective_scan_cuda_long_test.cpp.
// Compiled only when MDQN_HAS_CUDA_OPS; each case returns with a WARN when no CUDA device is present.
#include "tests/models/selective_scan_cuda_cases.h"

using namespace mdqn::testing::scan_cuda;  // NOLINT(build/namespaces): the cases' helpers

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
      {64, 128, 10, 16, 1},  // a second RL shape (L = 10, N = 16)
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

TEST_CASE("selective_scan cuda: the backward (ex2_poly decays) matches the CPU op over thousands of steps",
          "[models][selective_scan][cuda]") {
  if (!have_cuda()) return;
  // D = 70 and N = 5 as in the long-sequence cases: slowly decaying channels over thousands of steps
  // are where a biased decay shows most (the SFU's exp2f put an element of dC over the tolerance at
  // L = 4097); the RL shape is where the backward's time matters.
  uint64_t seed = 1500;
  for (int64_t L : {8, 300, 2047, 4097}) {
    Shape s;
    s.Dm = 70, s.L = L, s.N = 5;
    check_against_cpu(s, seed++);
  }
  const Shape rl{64, 256, 8, 32, 1};
  check_against_cpu(rl, seed++);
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
  const std::vector<torch::Tensor> x = on_cuda(in);
  auto call = [](const std::vector<torch::Tensor>& v) { return scan(v, true); };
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
  torch::Tensor plain;
  {
    torch::NoGradGuard no_grad;
    plain = scan(on_cuda(in), true);
  }
  const auto graded = run(leaves(in, torch::kCUDA, torch::kFloat32), torch::ones({s.Bsz, s.Dm, s.L}).cuda(), true);
  CHECK(torch::equal(plain, graded[0]));
}
