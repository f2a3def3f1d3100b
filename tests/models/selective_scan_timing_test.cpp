// Timing loops of the CPU selective scan and causal conv1d at the RL shape (Bsz 64, D 256, L 8,
// N 32), forward and backward, in the Mamba block's layouts. Hidden ([.]): run them by tag,
// `mdqn_models_tests "[scan_timing]"` and "[scan_timing_population]"; they print medians and check
// nothing. Run them with the training loop's allocator setting (core/allocator.h:
// MALLOC_MMAP_THRESHOLD_=268435456 MALLOC_TRIM_THRESHOLD_=536870912): with glibc's defaults the
// backward's temporaries are unmapped and faulted back on every call, and the medians drift by a
// third from one round to the next.
#include "tests/support/catch_torch.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <vector>

#include "models/ops/causal_conv1d.h"
#include "models/ops/selective_scan.h"
#include "tests/support/median_timing.h"

using mdqn::testing::median_us;

namespace {

constexpr int64_t kBsz = 64, kD = 256, kL = 8, kN = 32;

// The classic op, inputs as the Mamba block passes them: u, delta, z views of (Bsz, L, D) memory;
// B, C views of (Bsz, L, N) memory. With runs > 1, that many independent sets of inputs, one call
// each per timed iteration: separate runs in one process, the population form's baseline.
double classic_scan_us(int reps, int64_t runs = 1) {
  torch::manual_seed(0);
  const auto leaf = [](torch::Tensor t) { return t.set_requires_grad(true); };
  std::vector<std::vector<torch::Tensor>> sets;
  for (int64_t r = 0; r < runs; ++r)
    sets.push_back({leaf(torch::randn({kBsz, kL, kD})), leaf(0.5 * torch::rand({kBsz, kL, kD})),
                    leaf(-0.5 * torch::rand({kD, kN})), leaf(torch::randn({kBsz, kL, kN})),
                    leaf(torch::randn({kBsz, kL, kN})), leaf(torch::randn({kD})), leaf(torch::randn({kBsz, kL, kD})),
                    leaf(0.5 * torch::rand({kD}))});
  std::vector<torch::Tensor> g;  // each run its own upstream gradient, as each member has
  for (int64_t r = 0; r < runs; ++r) g.push_back(torch::randn({kBsz, kL, kD}).transpose(1, 2));
  return median_us(
      [&] {
        for (int64_t r = 0; r < runs; ++r) {
          const std::vector<torch::Tensor>& t = sets[r];
          const torch::Tensor y =
              mdqn::ops::selective_scan(t[0].transpose(1, 2), t[1].transpose(1, 2), t[2], t[3].transpose(1, 2),
                                        t[4].transpose(1, 2), t[5], t[6].transpose(1, 2), t[7], true);
          torch::autograd::grad({y}, t, {g[r]});
        }
      },
      reps);
}

// The forward alone, without grad (acting and target-network passes): the classic op on runs
// independent sets of inputs, or the population form on P members.
double scan_fwd_us(int reps, int64_t runs, bool population) {
  torch::manual_seed(0);
  const int64_t P = population ? runs : 1, sets = population ? 1 : runs;
  std::vector<std::vector<torch::Tensor>> in;
  for (int64_t r = 0; r < sets; ++r)
    in.push_back({torch::randn({P, kBsz, kL, kD}), 0.5 * torch::rand({P, kBsz, kL, kD}),
                  -0.5 * torch::rand({P, kD, kN}), torch::randn({P, kBsz, kL, kN}), torch::randn({P, kBsz, kL, kN}),
                  torch::randn({P, kD}), torch::randn({P, kBsz, kL, kD}), 0.5 * torch::rand({P, kD})});
  return median_us(
      [&] {
        for (const auto& t : in) {
          if (population) {
            mdqn::ops::selective_scan_population(t[0].transpose(2, 3), t[1].transpose(2, 3), t[2], t[3].transpose(2, 3),
                                                 t[4].transpose(2, 3), t[5], t[6].transpose(2, 3), t[7], true);
          } else {
            const auto m = [](const torch::Tensor& x) { return x[0].transpose(-2, -1); };
            mdqn::ops::selective_scan(m(t[0]), m(t[1]), t[2][0], m(t[3]), m(t[4]), t[5][0], m(t[6]), t[7][0], true);
          }
        }
      },
      reps);
}

double classic_conv_us(int reps, int64_t runs = 1) {
  torch::manual_seed(0);
  const auto leaf = [](torch::Tensor t) { return t.set_requires_grad(true); };
  std::vector<std::vector<torch::Tensor>> sets;
  for (int64_t r = 0; r < runs; ++r)
    sets.push_back({leaf(torch::randn({kBsz, kL, kD})), leaf(torch::randn({kD, 4})), leaf(torch::randn({kD}))});
  std::vector<torch::Tensor> g;
  for (int64_t r = 0; r < runs; ++r) g.push_back(torch::randn({kBsz, kL, kD}));
  return median_us(
      [&] {
        for (int64_t r = 0; r < runs; ++r) {
          const torch::Tensor y = mdqn::ops::causal_conv1d(sets[r][0], sets[r][1], sets[r][2]);
          torch::autograd::grad({y}, sets[r], {g[r]});
        }
      },
      reps);
}

// The population form, P members of that shape in the block's layouts: u, delta, z views of
// (P, Bsz, L, D) memory, B, C of (P, Bsz, L, N).
double population_scan_us(int64_t P, int reps) {
  torch::manual_seed(0);
  const auto leaf = [](torch::Tensor t) { return t.set_requires_grad(true); };
  const torch::Tensor u = leaf(torch::randn({P, kBsz, kL, kD})), delta = leaf(0.5 * torch::rand({P, kBsz, kL, kD}));
  const torch::Tensor z = leaf(torch::randn({P, kBsz, kL, kD}));
  const torch::Tensor A = leaf(-0.5 * torch::rand({P, kD, kN})), D = leaf(torch::randn({P, kD}));
  const torch::Tensor bias = leaf(0.5 * torch::rand({P, kD}));
  const torch::Tensor B = leaf(torch::randn({P, kBsz, kL, kN})), C = leaf(torch::randn({P, kBsz, kL, kN}));
  const torch::Tensor g = torch::randn({P, kBsz, kL, kD}).transpose(2, 3);
  return median_us(
      [&] {
        const torch::Tensor y =
            mdqn::ops::selective_scan_population(u.transpose(2, 3), delta.transpose(2, 3), A, B.transpose(2, 3),
                                                 C.transpose(2, 3), D, z.transpose(2, 3), bias, true);
        torch::autograd::grad({y}, {u, delta, A, B, C, D, z, bias}, {g});
      },
      reps);
}

double population_conv_us(int64_t P, int reps) {
  torch::manual_seed(0);
  const torch::Tensor x = torch::randn({P, kBsz, kL, kD}).set_requires_grad(true);
  const torch::Tensor w = torch::randn({P, kD, 4}).set_requires_grad(true);
  const torch::Tensor b = torch::randn({P, kD}).set_requires_grad(true);
  const torch::Tensor g = torch::randn({P, kBsz, kL, kD});
  return median_us(
      [&] {
        const torch::Tensor y = mdqn::ops::causal_conv1d(x, w, b);
        torch::autograd::grad({y}, {x, w, b}, {g});
      },
      reps);
}

}  // namespace

TEST_CASE("selective_scan timing: the population form at P = 1 and P = 15 against the classic op",
          "[.][scan_timing_population]") {
  // At P = 15 the inputs and gradients (~8 MB each) no longer fit the caches that hold one member's,
  // so the fair baseline is 15 separate classic runs, not 15 times one.
  for (int round = 0; round < 3; ++round) {
    const double classic = classic_scan_us(200), one = population_scan_us(1, 200);
    const double runs = classic_scan_us(20, 15), many = population_scan_us(15, 20);
    std::printf(
        "scan fwd+bwd: classic %.0f us, P=1 %.0f us; 15 classic runs %.0f us, P=15 %.0f us = %.2f x P=1, "
        "%.2f x the 15 runs\n",
        classic, one, runs, many, many / one, many / runs);
    const double f1 = scan_fwd_us(200, 1, false), fruns = scan_fwd_us(20, 15, false), f15 = scan_fwd_us(20, 15, true);
    std::printf(
        "scan fwd, no grad: classic %.0f us; 15 classic runs %.0f us, P=15 %.0f us = %.2f x classic, "
        "%.2f x the 15 runs\n",
        f1, fruns, f15, f15 / f1, f15 / fruns);
    const double cc = classic_conv_us(200), c1 = population_conv_us(1, 200);
    const double cruns = classic_conv_us(40, 15), c15 = population_conv_us(15, 40);
    std::printf(
        "conv fwd+bwd: classic %.0f us, P=1 %.0f us; 15 classic runs %.0f us, P=15 %.0f us = %.2f x P=1, "
        "%.2f x the 15 runs\n",
        cc, c1, cruns, c15, c15 / c1, c15 / cruns);
  }
}

TEST_CASE("selective_scan timing: classic RL shape, forward + backward", "[.][scan_timing]") {
  for (int round = 0; round < 3; ++round) {
    std::printf("classic scan fwd+bwd (64, 256, 8, 32): %.1f us\n", classic_scan_us(400));
    std::printf("classic scan fwd, no grad (64, 256, 8, 32): %.1f us\n", scan_fwd_us(400, 1, false));
    std::printf("classic conv fwd+bwd (64, 8, 256, K 4): %.1f us\n", classic_conv_us(400));
  }
}
