// Timing loops of the CPU selective scan and causal conv1d at the RL shape (Bsz 64, D 256, L 8,
// N 32), forward and backward, in the Mamba block's layouts. Hidden ([.]): run them by tag,
// `mdqn_models_tests "[scan_timing]"`; they print medians and check nothing.
#include "tests/support/catch_torch.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <vector>

#include "models/ops/causal_conv1d.h"
#include "models/ops/selective_scan.h"

namespace {

// Median wall time of fn in microseconds, after a few warm-up calls.
double median_us(const std::function<void()>& fn, int reps) {
  for (int i = 0; i < 5; ++i) fn();
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    fn();
    t.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(t.begin(), t.begin() + reps / 2, t.end());
  return t[reps / 2];
}

constexpr int64_t kBsz = 64, kD = 256, kL = 8, kN = 32;

// The classic op, inputs as the Mamba block passes them: u, delta, z views of (Bsz, L, D) memory;
// B, C views of (Bsz, L, N) memory.
double classic_scan_us(int reps) {
  torch::manual_seed(0);
  const auto leaf = [](torch::Tensor t) { return t.set_requires_grad(true); };
  const torch::Tensor u = leaf(torch::randn({kBsz, kL, kD})), delta = leaf(0.5 * torch::rand({kBsz, kL, kD}));
  const torch::Tensor z = leaf(torch::randn({kBsz, kL, kD}));
  const torch::Tensor A = leaf(-0.5 * torch::rand({kD, kN})), D = leaf(torch::randn({kD}));
  const torch::Tensor bias = leaf(0.5 * torch::rand({kD}));
  const torch::Tensor B = leaf(torch::randn({kBsz, kL, kN})), C = leaf(torch::randn({kBsz, kL, kN}));
  const torch::Tensor g = torch::randn({kBsz, kL, kD}).transpose(1, 2);
  return median_us(
      [&] {
        const torch::Tensor y = mdqn::ops::selective_scan(u.transpose(1, 2), delta.transpose(1, 2), A,
                                                          B.transpose(1, 2), C.transpose(1, 2), D,
                                                          z.transpose(1, 2), bias, true);
        torch::autograd::grad({y}, {u, delta, A, B, C, D, z, bias}, {g});
      },
      reps);
}

double classic_conv_us(int reps) {
  torch::manual_seed(0);
  const torch::Tensor x = torch::randn({kBsz, kL, kD}).set_requires_grad(true);
  const torch::Tensor w = torch::randn({kD, 4}).set_requires_grad(true);
  const torch::Tensor b = torch::randn({kD}).set_requires_grad(true);
  const torch::Tensor g = torch::randn({kBsz, kL, kD});
  return median_us(
      [&] {
        const torch::Tensor y = mdqn::ops::causal_conv1d(x, w, b);
        torch::autograd::grad({y}, {x, w, b}, {g});
      },
      reps);
}

}  // namespace

TEST_CASE("selective_scan timing: classic RL shape, forward + backward", "[.][scan_timing]") {
  for (int round = 0; round < 3; ++round) {
    std::printf("classic scan fwd+bwd (64, 256, 8, 32): %.1f us\n", classic_scan_us(400));
    std::printf("classic conv fwd+bwd (64, 8, 256, K 4): %.1f us\n", classic_conv_us(400));
  }
}
