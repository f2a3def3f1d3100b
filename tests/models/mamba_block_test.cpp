// Tests of MambaBlock: shapes, causality, mamba-ssm's initialisation, gradient flow, and the
// step-wise path reproducing the full-sequence forward.
#include "tests/support/catch_torch.h"

#include <cmath>

#include "models/mamba_block.h"
#include "models/encoders/mamba.h"
#include "tests/models/tensor_checks.h"

using mdqn::models::MambaBlock;
using mdqn::models::MambaConfig;

namespace {
MambaConfig small_config() {
  MambaConfig cfg;
  cfg.d_state = 16;
  return cfg;
}
}  // namespace

TEST_CASE("MambaBlock: output has the input's shape and the documented parameter shapes", "[models][mamba_block]") {
  torch::manual_seed(0);
  MambaBlock block(64, small_config());
  CHECK(block->forward(torch::randn({3, 10, 64})).sizes() == torch::IntArrayRef({3, 10, 64}));
  CHECK(block->d_inner() == 128);
  CHECK(block->dt_rank() == 4);
  int64_t count = 0;
  for (const auto& p : block->parameters()) count += p.numel();
  CHECK(count == 32640);  // mamba-ssm's Mamba at d_model 64, N 16
}

TEST_CASE("MambaBlock: changing step t+1 never changes outputs at steps <= t", "[models][mamba_block]") {
  torch::manual_seed(1);
  MambaBlock block(32, small_config());
  const torch::Tensor x = torch::randn({2, 12, 32});
  const torch::Tensor y = block->forward(x);
  for (int64_t t : {0, 5, 10}) {
    INFO("t = " << t);
    torch::Tensor x2 = x.clone();
    x2.narrow(1, t + 1, 12 - t - 1).add_(torch::randn({2, 12 - t - 1, 32}));
    const torch::Tensor y2 = block->forward(x2);
    CHECK(torch::equal(y2.narrow(1, 0, t + 1), y.narrow(1, 0, t + 1)));
    CHECK_FALSE(torch::allclose(y2.select(1, t + 1), y.select(1, t + 1)));
  }
}

TEST_CASE("MambaBlock: initialisation follows mamba-ssm", "[models][mamba_block]") {
  torch::manual_seed(2);
  MambaConfig cfg;
  cfg.d_state = 32;
  MambaBlock block(128, cfg);
  auto params = block->named_parameters();
  const torch::Tensor A_log = params["A_log"];
  CHECK(A_log.sizes() == torch::IntArrayRef({1, 256, 32}));  // (members, d_inner, d_state)
  const torch::Tensor expected = torch::log(torch::arange(1, 33, torch::kFloat32)).expand({1, 256, 32});
  CHECK(mdqn::testing::mismatch(A_log, expected, 0, 1e-6) == "");
  CHECK(torch::equal(params["D"], torch::ones({1, 256})));
  // softplus(dt bias) is log-uniform in [dt_min, dt_max): its log is uniform over that range.
  const torch::Tensor dt = torch::softplus(params["dt_proj.bias"].to(torch::kFloat64));
  CHECK(dt.min().item<double>() >= 0.001 * (1 - 1e-5));
  CHECK(dt.max().item<double>() <= 0.1 * (1 + 1e-5));
  const torch::Tensor logdt = torch::log(dt);
  const double mid = 0.5 * (std::log(0.001) + std::log(0.1));
  const double width = std::log(0.1) - std::log(0.001);
  CHECK(std::abs(logdt.mean().item<double>() - mid) < 0.1 * width);
  CHECK(std::abs(logdt.std().item<double>() - width / std::sqrt(12.0)) < 0.1 * width / std::sqrt(12.0));
  // dt_proj weight U(+-dt_rank^-1/2) with dt_rank = 8.
  const torch::Tensor w = params["dt_proj.weight"];
  CHECK(w.abs().max().item<double>() <= 1.0 / std::sqrt(8.0));
  CHECK(w.abs().max().item<double>() > 0.9 / std::sqrt(8.0));
  CHECK_FALSE(params.contains("in_proj.bias"));
  CHECK(params.contains("conv1d.bias"));
}

TEST_CASE("MambaBlock: gradients reach every parameter", "[models][mamba_block]") {
  torch::manual_seed(3);
  MambaBlock block(32, small_config());
  block->forward(torch::randn({2, 7, 32})).pow(2).sum().backward();
  for (const auto& p : block->named_parameters()) {
    INFO(p.key());
    REQUIRE(p.value().grad().defined());
    CHECK(p.value().grad().abs().sum().item<double>() > 0);
  }
}

TEST_CASE("MambaBlock: step-wise acting from a zero state reproduces the full forward", "[models][mamba_block]") {
  torch::manual_seed(4);
  MambaBlock block(32, small_config());
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({3, 9, 32});
  const torch::Tensor y = block->forward(x);
  auto state = block->initial_state(3);
  for (int64_t t = 0; t < 9; ++t) {
    INFO("t = " << t);
    CHECK(mdqn::testing::mismatch(block->step(x.select(1, t), state), y.select(1, t), 1e-4, 1e-5) == "");
  }
}

TEST_CASE("MambaEncoder: multi-layer pre-norm stack gives (B, d_model) and rescales out_proj",
          "[models][mamba_block]") {
  mdqn::models::QNetworkConfig cfg;
  cfg.d_model = 32;
  cfg.options<mdqn::models::MambaConfig>().d_state = 8;
  cfg.options<mdqn::models::MambaConfig>().n_layers = 3;
  torch::manual_seed(5);
  mdqn::models::MambaEncoderImpl enc(cfg, {6}, 5, /*members=*/1);
  CHECK(enc.forward(torch::randn({4, 5, 6})).sizes() == torch::IntArrayRef({4, 32}));
  CHECK(enc.blocks().size() == 3);
  // Linear default bound 1/sqrt(fan_in = 64), divided by sqrt(3).
  const double bound = 1.0 / std::sqrt(64.0) / std::sqrt(3.0);
  CHECK(enc.blocks()[0]->out_proj->weight.abs().max().item<double>() <= bound);
}

TEST_CASE("MambaBlock: last_only gives the full forward's last step", "[models][mamba_block]") {
  torch::manual_seed(6);
  MambaBlock block(32, small_config());
  const torch::Tensor x = torch::randn({3, 7, 32});
  const torch::Tensor full = block->forward(x);
  const torch::Tensor last = block->forward(x, /*last_only=*/true);
  CHECK(last.sizes() == torch::IntArrayRef({3, 1, 32}));
  CHECK(mdqn::testing::mismatch(last.select(1, 0), full.select(1, 6), 1e-6, 1e-6) == "");
}

TEST_CASE("MambaBlock: last_only's gradients equal the full forward's through its last step",
          "[models][mamba_block]") {
  // last_only projects z and C for the last step only and scans with selective_scan_last; every
  // parameter's and the input's gradient must match the full path's.
  for (bool bias : {false, true}) {
    INFO("bias " << bias);
    torch::manual_seed(7);
    mdqn::models::MambaConfig cfg = small_config();
    cfg.bias = bias;
    MambaBlock block(32, cfg);
    const torch::Tensor x = torch::randn({3, 7, 32});
    const torch::Tensor g = torch::randn({3, 32});
    std::vector<std::vector<torch::Tensor>> grads;
    for (bool last_only : {false, true}) {
      const torch::Tensor xi = x.clone().set_requires_grad(true);
      block->zero_grad();
      const torch::Tensor y = block->forward(xi, last_only);
      (y.select(1, y.size(1) - 1) * g).sum().backward();
      grads.push_back({xi.grad().clone()});
      for (const auto& p : block->parameters()) grads.back().push_back(p.grad().clone());
    }
    const auto names = block->named_parameters().keys();
    for (size_t i = 0; i < grads[0].size(); ++i) {
      INFO((i == 0 ? std::string("input") : names[i - 1]));
      CHECK(mdqn::testing::mismatch(grads[1][i], grads[0][i], 1e-5, 1e-6) == "");
    }
  }
}
