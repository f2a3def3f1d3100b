// FlatAdam against LibTorch's own Adam / AdamW: same trajectory, gradients living in the flat
// buffer, clipping as clip_grad_norm_, and checkpoint round trips (including a network whose
// parameters torch::load replaced).
#include "core/flat_optimizer.h"
#include "models/q_network.h"

#include <torch/torch.h>

#include <catch2/catch.hpp>

#include <filesystem>
#include <string>

#include "tests/support/temp_dir.h"

using mdqn::core::FlatAdam;
using mdqn::core::FlatAdamOptions;

namespace {

torch::nn::Sequential make_net(int seed) {
  torch::manual_seed(seed);
  return torch::nn::Sequential(torch::nn::Linear(7, 16), torch::nn::ReLU(), torch::nn::Linear(16, 3));
}

torch::Tensor loss_of(torch::nn::Sequential& net, int step) {
  torch::manual_seed(1000 + step);
  const torch::Tensor x = torch::randn({5, 7});
  return net->forward(x).pow(2).mean() * 10.0;
}

}  // namespace

TEST_CASE("FlatAdam follows torch::optim::AdamW and Adam step for step", "[core][optimizer]") {
  for (bool decoupled : {true, false})
    for (bool amsgrad : {false, true}) {
      INFO("decoupled " << decoupled << ", amsgrad " << amsgrad);
      auto ref_net = make_net(3), flat_net = make_net(3);
      FlatAdamOptions o;
      o.lr = 1e-2, o.eps = 1e-8, o.amsgrad = amsgrad, o.decoupled_weight_decay = decoupled;
      o.weight_decay = 0.05;
      std::unique_ptr<torch::optim::Optimizer> ref;
      if (decoupled)
        ref = std::make_unique<torch::optim::AdamW>(
            ref_net->parameters(), torch::optim::AdamWOptions(o.lr).weight_decay(o.weight_decay).amsgrad(amsgrad));
      else
        ref = std::make_unique<torch::optim::Adam>(
            ref_net->parameters(), torch::optim::AdamOptions(o.lr).weight_decay(o.weight_decay).amsgrad(amsgrad));
      FlatAdam flat(flat_net->parameters(), o);
      for (int step = 0; step < 25; ++step) {
        ref->zero_grad();
        loss_of(ref_net, step).backward();
        ref->step();
        flat.zero_flat_grad();
        loss_of(flat_net, step).backward();
        flat.step();
      }
      CHECK(mdqn::models::max_parameter_difference(*ref_net, *flat_net) < 1e-6);
      CHECK(flat.steps_taken() == 25);
    }
}

TEST_CASE("FlatAdam: gradients accumulate into the flat buffer and clip like clip_grad_norm_", "[core][optimizer]") {
  auto ref_net = make_net(5), flat_net = make_net(5);
  FlatAdam flat(flat_net->parameters(), FlatAdamOptions{});
  flat.zero_flat_grad();
  loss_of(flat_net, 0).backward();
  loss_of(ref_net, 0).backward();
  // Every gradient is a view of one buffer: the parameters' storage is shared.
  auto fp = flat_net->parameters();
  for (size_t i = 1; i < fp.size(); ++i) CHECK(fp[i].grad().is_alias_of(fp[0].grad()));
  const double ref_norm = torch::nn::utils::clip_grad_norm_(ref_net->parameters(), 0.1);
  const double norm = flat.clip_grad_norm(0.1);
  CHECK(norm == Approx(ref_norm).epsilon(1e-6));
  REQUIRE(norm > 0.1);  // the case must actually clip
  auto rp = ref_net->parameters();
  for (size_t i = 0; i < fp.size(); ++i) CHECK((fp[i].grad() - rp[i].grad()).abs().max().item<double>() < 1e-7);
  // No clipping when max_norm <= 0: the norm is still reported.
  flat.zero_flat_grad();
  loss_of(flat_net, 1).backward();
  const torch::Tensor before = fp[0].grad().clone();
  CHECK(flat.clip_grad_norm(0.0) > 0);
  CHECK(torch::equal(before, fp[0].grad()));
}

TEST_CASE("FlatAdam: clipping on the device gives the host-side clipping's bits", "[core][optimizer]") {
  // 0.1 clips, 1e6 does not (factor 1), 0 disables clipping.
  for (const double max_norm : {0.1, 1e6, 0.0}) {
    INFO("max_norm " << max_norm);
    auto host_net = make_net(9), dev_net = make_net(9);
    FlatAdam host(host_net->parameters(), FlatAdamOptions{}), dev(dev_net->parameters(), FlatAdamOptions{});
    host.zero_flat_grad(), dev.zero_flat_grad();
    loss_of(host_net, 2).backward();
    loss_of(dev_net, 2).backward();
    const double host_norm = host.clip_grad_norm(max_norm);
    const torch::Tensor dev_norm = dev.clip_grad_norm_on_device(max_norm);
    CHECK(dev_norm.dim() == 0);
    CHECK(dev_norm.item<double>() == host_norm);
    auto hp = host_net->parameters(), dp = dev_net->parameters();
    for (size_t i = 0; i < hp.size(); ++i) CHECK(torch::equal(hp[i].grad(), dp[i].grad()));
  }
}

TEST_CASE("FlatAdam: save/load continues identically, also after torch::load replaced the parameters",
          "[core][optimizer]") {
  mdqn::testing::TempDir dir;
  const std::string net_path = (dir.path() / "net.pt").string(), opt_path = (dir.path() / "opt.pt").string();
  auto a = make_net(7);
  FlatAdam opt_a(a->parameters(), FlatAdamOptions{});
  for (int s = 0; s < 5; ++s) {
    opt_a.zero_flat_grad();
    loss_of(a, s).backward();
    opt_a.step();
  }
  torch::save(a, net_path);
  torch::save(opt_a, opt_path);
  // A fresh process: new network and optimizer, then the checkpoint, in the trainer's order.
  auto b = make_net(8);
  FlatAdam opt_b(b->parameters(), FlatAdamOptions{});
  torch::load(b, net_path);
  torch::load(opt_b, opt_path);
  CHECK(opt_b.steps_taken() == 5);
  for (int s = 5; s < 10; ++s) {
    opt_a.zero_flat_grad();
    loss_of(a, s).backward();
    opt_a.step();
    opt_b.zero_flat_grad();
    loss_of(b, s).backward();
    opt_b.step();
  }
  CHECK(mdqn::models::max_parameter_difference(*a, *b) == 0.0);
  CHECK(!torch::equal(a->parameters()[0], make_net(7)->parameters()[0]));  // it did train

  // Moments of a different network are refused with a clear message.
  auto small = torch::nn::Sequential(torch::nn::Linear(2, 2));
  FlatAdam opt_small(small->parameters(), FlatAdamOptions{});
  CHECK_THROWS_WITH(torch::load(opt_small, opt_path), Catch::Contains("a checkpoint of another network"));
}
