// The GRU encoder against LibTorch's own GRU, its population axis, and its config checks. The
// kind-generic tests (q_network_test, export_test, the learner and trainer tests) cover it too,
// through the registry.
#include "models/encoders/gru.h"

#include <catch2/catch.hpp>

#include "models/q_network.h"

using mdqn::models::GruConfig;
using mdqn::models::PopGru;
using mdqn::models::QNetworkConfig;

namespace {

// torch::nn::GRU with member `m` of `pop`'s weights.
torch::nn::GRU stock_gru_of(PopGru& pop, int64_t member, int64_t in, int64_t hidden, int64_t layers) {
  torch::nn::GRU gru(torch::nn::GRUOptions(in, hidden).num_layers(layers).batch_first(true));
  torch::NoGradGuard no_grad;
  for (auto& p : gru->named_parameters()) p.value().copy_(pop->named_parameters()[p.key()].select(0, member));
  return gru;
}

}  // namespace

TEST_CASE("GRU: each member computes torch::nn::GRU's last output", "[models][gru]") {
  for (int64_t layers : {1, 2}) {
    torch::manual_seed(3);
    PopGru pop(/*members=*/3, /*input_size=*/5, /*hidden=*/7, layers);
    const torch::Tensor x = torch::randn({3, 4, 6, 5});  // (P, B, T, in)
    const torch::Tensor got = pop->forward_last(x);
    REQUIRE(got.sizes() == torch::IntArrayRef({3, 4, 7}));
    for (int64_t m = 0; m < 3; ++m) {
      torch::nn::GRU stock = stock_gru_of(pop, m, 5, 7, layers);
      const torch::Tensor out = std::get<0>(stock->forward(x.select(0, m)));
      CHECK(torch::allclose(got.select(0, m), out.select(1, 5), 1e-5, 1e-6));
    }
  }
}

TEST_CASE("GRU: one member is initialised like torch::nn::GRU from the same seed", "[models][gru]") {
  torch::manual_seed(11);
  PopGru pop(1, 5, 7, 2);
  torch::manual_seed(11);
  torch::nn::GRU stock(torch::nn::GRUOptions(5, 7).num_layers(2).batch_first(true));
  for (auto& p : stock->named_parameters())
    CHECK(torch::equal(pop->named_parameters()[p.key()].select(0, 0), p.value()));
}

TEST_CASE("GRU encoder: the history matters, gru.hidden projects to d_model", "[models][gru]") {
  QNetworkConfig cfg;
  cfg.encoder = "gru";
  cfg.d_model = 16;
  cfg.embedding.hidden = {8};
  cfg.options<GruConfig>().hidden = 12;
  torch::manual_seed(0);
  mdqn::models::QNetwork net(cfg, std::vector<int64_t>{3}, 4, 6);
  const torch::Tensor a = torch::randn({2, 6, 3});
  torch::Tensor b = a.clone();
  b.select(1, 0).add_(1.0);  // only the oldest step differs
  CHECK(net->forward(a).sizes() == torch::IntArrayRef({2, 4}));
  CHECK_FALSE(torch::allclose(net->forward(a), net->forward(b)));
  CHECK(net->named_parameters().contains("encoder.proj.weight"));
}

TEST_CASE("GRU encoder: out-of-range options name the key", "[models][gru]") {
  QNetworkConfig cfg;
  cfg.encoder = "gru";
  cfg.options<GruConfig>().num_layers = 0;
  CHECK_THROWS_WITH(mdqn::models::QNetwork(cfg, std::vector<int64_t>{3}, 4, 6),
                    Catch::Contains("model.gru.num_layers: expected an integer in [1, 64], got 0"));
}
