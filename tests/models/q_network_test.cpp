// Tests of QNetwork and the encoders: shapes for every kind, T = 1, determinism under a seed,
// save/load round trip, target-network copies and input errors.
#include "tests/support/catch_torch.h"

#include <string>
#include <vector>

#include "models/q_network.h"
#include "tests/models/tensor_checks.h"
#include "tests/support/temp_dir.h"
#include "models/mamba_block.h"
#include "models/encoders/transformer.h"
#include "models/encoders/encoder_kind.h"

using mdqn::models::QNetwork;
using mdqn::models::QNetworkConfig;
using Shape = std::vector<int64_t>;

namespace {

QNetworkConfig config_for(const std::string& encoder) {
  QNetworkConfig cfg;
  cfg.encoder = encoder;
  cfg.d_model = 32;
  cfg.embedding.hidden = {48};
  cfg.options<mdqn::models::MambaConfig>().d_state = 8;
  cfg.options<mdqn::models::TransformerConfig>().n_heads = 4;
  return cfg;
}

// Every registered encoder kind: a new kind is covered by these tests without editing them.
const std::vector<std::string> kKinds = mdqn::models::encoder_names();

}  // namespace

TEST_CASE("QNetwork: every encoder kind maps (B, T, obs) to (B, num_actions)", "[models][q_network]") {
  for (const auto& kind : kKinds)
    for (bool dueling : {false, true}) {
      INFO(kind << " dueling=" << dueling);
      torch::manual_seed(0);
      QNetworkConfig cfg = config_for(kind);
      cfg.dueling = dueling;
      cfg.head_hidden = dueling ? std::vector<int64_t>{16} : std::vector<int64_t>{};
      QNetwork net(cfg, Shape{5, 5}, 5, 8);
      const torch::Tensor q = net->forward(torch::randn({3, 8, 5, 5}));
      CHECK(q.sizes() == torch::IntArrayRef({3, 5}));
      CHECK(torch::isfinite(q).all().item<bool>());
      CHECK(net->num_actions() == 5);
      CHECK(net->config().encoder == kind);
      // T = 1 is the first step of an episode for a sequence-free acting path.
      CHECK(net->forward(torch::randn({2, 1, 5, 5})).sizes() == torch::IntArrayRef({2, 5}));
    }
}

TEST_CASE("QNetwork: the same seed builds the same network and gives the same Q values", "[models][q_network]") {
  for (const auto& kind : kKinds) {
    INFO(kind);
    torch::manual_seed(7);
    QNetwork a(config_for(kind), Shape{8}, 4, 10);
    torch::manual_seed(7);
    QNetwork b(config_for(kind), Shape{8}, 4, 10);
    const torch::Tensor x = torch::randn({4, 10, 8});
    CHECK(torch::equal(a->forward(x), b->forward(x)));
    torch::manual_seed(8);
    QNetwork c(config_for(kind), Shape{8}, 4, 10);
    CHECK_FALSE(torch::equal(a->forward(x), c->forward(x)));
  }
}

TEST_CASE("QNetwork: sequence encoders use the history, the DQN encoder only the last observation",
          "[models][q_network]") {
  for (const auto& kind : kKinds) {
    INFO(kind);
    torch::manual_seed(1);
    QNetwork net(config_for(kind), Shape{8}, 4, 6);
    torch::Tensor x = torch::randn({2, 6, 8});
    torch::Tensor y = x.clone();
    y.select(1, 0).add_(1.0);  // change only the oldest observation
    const bool same = torch::equal(net->forward(x), net->forward(y));
    CHECK(same == (kind == "dqn"));
  }
}

TEST_CASE("QNetwork: save and load round-trips every parameter", "[models][q_network]") {
  mdqn::testing::TempDir dir;
  for (const auto& kind : kKinds) {
    INFO(kind);
    torch::manual_seed(2);
    QNetwork a(config_for(kind), Shape{8}, 4, 6);
    const std::string path = (dir.path() / (kind + ".pt")).string();
    torch::save(a, path);
    torch::manual_seed(3);
    QNetwork b(config_for(kind), Shape{8}, 4, 6);
    torch::load(b, path);
    const torch::Tensor x = torch::randn({3, 6, 8});
    CHECK(torch::equal(a->forward(x), b->forward(x)));
  }
}

TEST_CASE("QNetwork: gradients reach every parameter of every kind", "[models][q_network]") {
  for (const auto& kind : kKinds) {
    INFO(kind);
    torch::manual_seed(4);
    QNetworkConfig cfg = config_for(kind);
    cfg.dueling = true;
    QNetwork net(cfg, Shape{8}, 4, 6);
    net->forward(torch::randn({3, 6, 8})).pow(2).sum().backward();
    for (const auto& p : net->named_parameters()) {
      INFO(p.key());
      REQUIRE(p.value().grad().defined());
      CHECK(p.value().grad().abs().sum().item<double>() > 0);
    }
  }
}

TEST_CASE("QNetwork: pixel frames (uint8, 84x84) go through the Nature CNN per frame", "[models][q_network]") {
  torch::manual_seed(5);
  QNetworkConfig cfg = config_for("mamba");
  cfg.embedding.kind = "nature_cnn";
  QNetwork net(cfg, Shape{84, 84}, 6, 4);
  const torch::Tensor frames = torch::randint(0, 256, {2, 4, 84, 84}, torch::kUInt8);
  const torch::Tensor q = net->forward(frames);
  CHECK(q.sizes() == torch::IntArrayRef({2, 6}));
  CHECK(torch::allclose(q, net->forward(frames.to(torch::kFloat32))));
}

TEST_CASE("copy_parameters: tau = 1 copies, tau < 1 blends, mismatches throw", "[models][q_network]") {
  torch::manual_seed(6);
  QNetwork online(config_for("mamba"), Shape{8}, 4, 6);
  QNetwork target(config_for("mamba"), Shape{8}, 4, 6);
  const torch::Tensor x = torch::randn({2, 6, 8});
  CHECK_FALSE(torch::equal(online->forward(x), target->forward(x)));
  const auto before = target->named_parameters()["head.q.0.weight"].clone();
  mdqn::models::copy_parameters(*online, *target, 0.25);
  const auto expected = 0.25 * online->named_parameters()["head.q.0.weight"] + 0.75 * before;
  CHECK(torch::allclose(target->named_parameters()["head.q.0.weight"], expected));
  mdqn::models::copy_parameters(*online, *target);
  CHECK(torch::equal(online->forward(x), target->forward(x)));
  QNetwork other(config_for("lstm"), Shape{8}, 4, 6);
  CHECK_THROWS_AS(mdqn::models::copy_parameters(*online, *other), std::invalid_argument);
  CHECK_THROWS_AS(mdqn::models::copy_parameters(*online, *target, 1.5), std::invalid_argument);
  // max_parameter_difference: 0 after a hard copy, the largest change after one, an error on a mismatch.
  CHECK(mdqn::models::max_parameter_difference(*online, *target) == 0.0);
  {
    torch::NoGradGuard no_grad;
    target->named_parameters()["head.q.0.weight"][0][0] += 0.5;
  }
  CHECK(mdqn::models::max_parameter_difference(*online, *target) == Approx(0.5).epsilon(1e-6));
  CHECK_THROWS_AS(mdqn::models::max_parameter_difference(*online, *other), std::invalid_argument);
}

TEST_CASE("QNetwork: bad configs and inputs raise clear errors", "[models][q_network]") {
  using Catch::Matchers::Contains;
  QNetworkConfig bad = config_for("s4");
  CHECK_THROWS_WITH(QNetwork(bad, Shape{8}, 4, 6), Contains("model.encoder") && Contains("s4"));
  QNetworkConfig heads = config_for("transformer");
  heads.options<mdqn::models::TransformerConfig>().n_heads = 5;
  CHECK_THROWS_WITH(QNetwork(heads, Shape{8}, 4, 6), Contains("n_heads") && Contains("32"));
  CHECK_THROWS_WITH(QNetwork(config_for("dqn"), Shape{8}, 0, 6), Contains("num_actions"));
  QNetwork net(config_for("mamba"), Shape{8}, 4, 6);
  CHECK_THROWS_WITH(net->forward(torch::randn({2, 6, 7})), Contains("obs_seq") && Contains("[2, 6, 7]"));
  QNetwork tr(config_for("transformer"), Shape{8}, 4, 6);
  CHECK_THROWS_WITH(tr->forward(torch::randn({2, 7, 8})), Contains("T = 7") && Contains("sequence_length = 6"));
}
