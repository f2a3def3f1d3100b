// Tests of ops::causal_conv1d against torch::conv1d (depthwise, left padding K - 1), values and
// gradients, including strided channels-last inputs.
#include "tests/support/catch_torch.h"

#include <vector>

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
        const torch::Tensor out =
            mdqn::ops::causal_conv1d(x, w, with_bias ? c10::optional<torch::Tensor>(b) : c10::nullopt);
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

namespace {

using mdqn::ops::causal_conv1d;

c10::optional<torch::Tensor> opt_bias(const torch::Tensor& b, bool with_bias) {
  return with_bias ? c10::optional<torch::Tensor>(b) : c10::nullopt;
}

// A population member's own leaf: a copy of row p that requires grad.
torch::Tensor member_leaf(const torch::Tensor& t, int64_t p) {
  return t.select(0, p).detach().clone().set_requires_grad(true);
}

}  // namespace

TEST_CASE("causal_conv1d: the population form equals per-member calls bit for bit, values and gradients",
          "[models][causal_conv1d]") {
  const int64_t P = 3, B = 2, C = 5;
  for (torch::Dtype dtype : {torch::kFloat32, torch::kFloat64})
    for (int64_t K : {1, 2, 4})
      for (int64_t L : {1, 3, 9})
        for (bool with_bias : {true, false})
          for (bool batch_major : {false, true}) {
            INFO("dtype=" << dtype << " K=" << K << " L=" << L << " bias=" << with_bias
                          << " batch_major=" << batch_major);
            torch::manual_seed(K * 100 + L);
            const auto o = torch::TensorOptions().dtype(dtype);
            // x is a channel slice of a wider (P, B, L, 2C) tensor, as in the Mamba block; or of
            // (B, P, L, 2C) memory, members not outermost.
            const torch::Tensor wide =
                (batch_major ? torch::randn({B, P, L, 2 * C}, o).transpose(0, 1) : torch::randn({P, B, L, 2 * C}, o))
                    .detach()
                    .set_requires_grad(true);
            const torch::Tensor w = torch::randn({P, C, K}, o).set_requires_grad(true);
            const torch::Tensor b = torch::randn({P, C}, o).set_requires_grad(true);
            const torch::Tensor out = causal_conv1d(wide.narrow(3, 0, C), w, opt_bias(b, with_bias));
            REQUIRE(out.sizes() == torch::IntArrayRef({P, B, L, C}));
            CHECK(out.is_contiguous());
            const torch::Tensor g = torch::randn({P, B, L, C}, o);
            const auto grads = torch::autograd::grad({out}, {wide, w, b}, {g}, true, false, true);
            std::vector<torch::Tensor> outs, dx, dw, db;
            for (int64_t p = 0; p < P; ++p) {
              const torch::Tensor wide_p = member_leaf(wide, p), w_p = member_leaf(w, p), b_p = member_leaf(b, p);
              const torch::Tensor out_p = causal_conv1d(wide_p.narrow(2, 0, C), w_p, opt_bias(b_p, with_bias));
              const auto gp = torch::autograd::grad({out_p}, {wide_p, w_p, b_p}, {g[p]}, true, false, true);
              outs.push_back(out_p), dx.push_back(gp[0]), dw.push_back(gp[1]), db.push_back(gp[2]);
            }
            CHECK(torch::equal(out, torch::stack(outs)));
            CHECK(torch::equal(grads[0], torch::stack(dx)));
            CHECK(torch::equal(grads[1], torch::stack(dw)));
            if (with_bias) CHECK(torch::equal(grads[2], torch::stack(db)));
          }
}

TEST_CASE("causal_conv1d: the population form's composed path (used on CUDA) equals its CPU kernel",
          "[models][causal_conv1d]") {
  torch::manual_seed(2);
  const int64_t P = 3;
  // Members laid out batch-major and x with a non-unit channel stride (the fused op copies it once).
  const torch::Tensor x = torch::randn({4, P, 7, 6}, torch::kFloat64).transpose(0, 1).detach().set_requires_grad(true);
  const torch::Tensor w = torch::randn({P, 6, 4}, torch::kFloat64).set_requires_grad(true);
  const torch::Tensor b = torch::randn({P, 6}, torch::kFloat64).set_requires_grad(true);
  for (bool channel_strided : {false, true}) {
    INFO("channel_strided=" << channel_strided);
    const torch::Tensor xin = channel_strided ? torch::stack({x, x}, 4).select(4, 0) : x;
    const torch::Tensor fused = causal_conv1d(xin, w, b);
    const torch::Tensor composed = mdqn::ops::causal_conv1d_composed(xin, w, b);
    CHECK(mismatch(composed, fused, 1e-6, 1e-6) == "");
    const torch::Tensor g = torch::randn_like(fused);
    const auto gf = torch::autograd::grad({fused}, {x, w, b}, {g}, true, false, true);
    const auto gc = torch::autograd::grad({composed}, {x, w, b}, {g}, true, false, true);
    for (int i = 0; i < 3; ++i) CHECK(mismatch(gc[i], gf[i], 1e-6, 1e-6) == "");
  }
}

TEST_CASE("causal_conv1d: bad population shapes raise errors naming the argument and the expected shape",
          "[models][causal_conv1d]") {
  using Catch::Matchers::Contains;
  const torch::Tensor x = torch::randn({3, 2, 4, 6});
  CHECK_THROWS_WITH(causal_conv1d(x.unsqueeze(0), torch::randn({3, 6, 4}), c10::nullopt),
                    Contains("'x'") && Contains("(P, B, L, C)"));
  CHECK_THROWS_WITH(causal_conv1d(x, torch::randn({6, 4}), c10::nullopt),
                    Contains("'weight'") && Contains("(P, C, K)") && Contains("P = 3, C = 6"));
  CHECK_THROWS_WITH(causal_conv1d(x, torch::randn({2, 6, 4}), c10::nullopt), Contains("'weight'") && Contains("P = 3"));
  CHECK_THROWS_WITH(causal_conv1d(x, torch::randn({3, 6, 4}), torch::randn({6})),
                    Contains("'bias'") && Contains("(P, C) = (3, 6)"));
  CHECK_THROWS_WITH(mdqn::ops::causal_conv1d_composed(x, torch::randn({3, 5, 4}), c10::nullopt),
                    Contains("'weight'") && Contains("(P, C, K)"));
}
