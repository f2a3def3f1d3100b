// Tests of ops::causal_conv1d against torch::conv1d (depthwise, left padding K - 1), values and
// gradients, including strided channels-last inputs.
#include "tests/support/catch_torch.h"

#include "models/ops/causal_conv1d.h"
#include "tests/models/tensor_checks.h"

using mdqn::testing::mismatch;

TEST_CASE("causal_conv1d: matches a truncated depthwise torch::conv1d in value and gradients",
          "[models][causal_conv1d]") {
  for (int64_t K : {1, 2, 4})
    for (int64_t L : {1, 3, 9})
      for (bool with_bias : {true, false}) {
        INFO("K=" << K << " L=" << L << " bias=" << with_bias);
        torch::manual_seed(0);
        const int64_t B = 3, C = 5;
        // x is a channel slice of a wider (B, L, 2C) tensor, as in the Mamba block.
        const torch::Tensor wide = torch::randn({B, L, 2 * C}, torch::kFloat64).set_requires_grad(true);
        const torch::Tensor w = torch::randn({C, K}, torch::kFloat64).set_requires_grad(true);
        const torch::Tensor b = torch::randn({C}, torch::kFloat64).set_requires_grad(true);
        const torch::Tensor x = wide.narrow(2, 0, C);
        const torch::Tensor out = mdqn::ops::causal_conv1d(x, w, with_bias ? c10::optional<torch::Tensor>(b) : c10::nullopt);
        const torch::Tensor ref =
            torch::conv1d(x.transpose(1, 2), w.unsqueeze(1), with_bias ? b : torch::Tensor(), 1, K - 1, 1, C)
                .narrow(2, 0, L)
                .transpose(1, 2);
        CHECK(mismatch(out, ref, 1e-12, 1e-12) == "");
        const torch::Tensor g = torch::randn_like(ref);
        const auto grads = torch::autograd::grad({out}, {wide, w, b}, {g}, true, false, true);
        const auto grads_ref = torch::autograd::grad({ref}, {wide, w, b}, {g}, true, false, true);
        CHECK(mismatch(grads[0], grads_ref[0], 1e-12, 1e-12) == "");
        CHECK(mismatch(grads[1], grads_ref[1], 1e-12, 1e-12) == "");
        if (with_bias) CHECK(mismatch(grads[2], grads_ref[2], 1e-12, 1e-12) == "");
      }
}

TEST_CASE("causal_conv1d: bad shapes raise errors naming the argument", "[models][causal_conv1d]") {
  using Catch::Matchers::Contains;
  const torch::Tensor x = torch::randn({2, 4, 6});
  CHECK_THROWS_WITH(mdqn::ops::causal_conv1d(x.flatten(), torch::randn({6, 4}), c10::nullopt), Contains("'x'"));
  CHECK_THROWS_WITH(mdqn::ops::causal_conv1d(x, torch::randn({5, 4}), c10::nullopt),
                    Contains("'weight'") && Contains("C = 6"));
  CHECK_THROWS_WITH(mdqn::ops::causal_conv1d(x, torch::randn({6, 4}), torch::randn({3})), Contains("'bias'"));
}

TEST_CASE("causal_conv1d: the composed path (used on CUDA) equals the CPU kernel", "[models][causal_conv1d]") {
  torch::manual_seed(1);
  const torch::Tensor x = torch::randn({3, 7, 6}, torch::kFloat64).set_requires_grad(true);
  const torch::Tensor w = torch::randn({6, 4}, torch::kFloat64).set_requires_grad(true);
  const torch::Tensor b = torch::randn({6}, torch::kFloat64).set_requires_grad(true);
  const torch::Tensor fused = mdqn::ops::causal_conv1d(x, w, b);
  const torch::Tensor composed = mdqn::ops::causal_conv1d_composed(x, w, b);
  CHECK(mismatch(composed, fused, 1e-12, 1e-12) == "");
  const torch::Tensor g = torch::randn_like(fused);
  const auto gf = torch::autograd::grad({fused}, {x, w, b}, {g}, true, false, true);
  const auto gc = torch::autograd::grad({composed}, {x, w, b}, {g}, true, false, true);
  for (int i = 0; i < 3; ++i) CHECK(mismatch(gc[i], gf[i], 1e-12, 1e-12) == "");
}
