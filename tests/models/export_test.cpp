// TorchScript policy export: exported vs native Q-values for every encoder kind and both
// embeddings, the input-shape error, metadata in the archive and the check sidecar.
#include "tests/support/catch_torch.h"

#include <torch/script.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "models/export/policy_export.h"
#include "models/export/torchscript_source.h"
#include "models/q_network.h"
#include "tests/support/temp_dir.h"
#include "models/mamba_block.h"
#include "models/encoders/transformer.h"
#include "models/encoders/lstm.h"
#include "models/encoders/encoder_kind.h"

using mdqn::models::QNetwork;
using mdqn::models::QNetworkConfig;
using Shape = std::vector<int64_t>;

namespace {

struct Case {
  std::string name;
  QNetworkConfig cfg;
  Shape obs;
};

QNetworkConfig base(const std::string& encoder, const std::string& embedding) {
  QNetworkConfig cfg;
  cfg.encoder = encoder;
  cfg.d_model = 32;
  cfg.embedding.kind = embedding;
  cfg.embedding.hidden = {48};
  cfg.options<mdqn::models::MambaConfig>().d_state = 8;
  cfg.options<mdqn::models::TransformerConfig>().n_heads = 4;
  cfg.options<mdqn::models::TransformerConfig>().n_layers = 2;
  return cfg;
}

std::vector<Case> cases() {
  std::vector<Case> out;
  for (const std::string kind : mdqn::models::encoder_names()) {
    out.push_back({kind + "/mlp", base(kind, "mlp"), Shape{5, 5}});
    out.push_back({kind + "/nature_cnn", base(kind, "nature_cnn"), Shape{2, 84, 84}});
  }
  // Variants that change the script's structure.
  Case dueling{"mamba/mlp dueling, 2 layers, head MLP", base("mamba", "mlp"), Shape{8}};
  dueling.cfg.dueling = true;
  dueling.cfg.head_hidden = {16};
  dueling.cfg.options<mdqn::models::MambaConfig>().n_layers = 2;
  dueling.cfg.options<mdqn::models::MambaConfig>().bias = true;
  out.push_back(dueling);
  Case lstm{"lstm/mlp 2 layers, hidden 24 (projection)", base("lstm", "mlp"), Shape{8}};
  lstm.cfg.options<mdqn::models::LstmConfig>().num_layers = 2;
  lstm.cfg.options<mdqn::models::LstmConfig>().hidden = 24;
  out.push_back(lstm);
  Case pre{"transformer/mlp pre-LN, no hidden embedding layer", base("transformer", "mlp"), Shape{8}};
  pre.cfg.options<mdqn::models::TransformerConfig>().pre_ln = true;
  pre.cfg.embedding.hidden = {};
  out.push_back(pre);
  return out;
}

// Moves every weight off its initial value (zero positional table, D = 1, ...) so that a script
// that skipped a parameter would be caught.
QNetwork perturbed(const Case& c, int64_t T) {
  torch::manual_seed(7);
  QNetwork net(c.cfg, c.obs, 5, T);
  torch::NoGradGuard no_grad;
  for (auto& p : net->parameters()) p.add_(torch::randn_like(p) * 0.05);
  net->eval();
  return net;
}

double max_diff(const torch::Tensor& a, const torch::Tensor& b) { return (a - b).abs().max().item<double>(); }

}  // namespace

TEST_CASE("Policy export: exported Q-values match the native network for every encoder and embedding",
          "[models][export]") {
  const int64_t T = 6;
  for (const Case& c : cases()) {
    DYNAMIC_SECTION(c.name) {
      QNetwork net = perturbed(c, T);
      torch::jit::Module module = mdqn::models::build_policy_module(*net);
      torch::NoGradGuard no_grad;
      for (int64_t t : {T, int64_t{3}, int64_t{1}}) {
        INFO("T = " << t);
        const torch::Tensor obs = mdqn::models::sample_observations(*net, 3, t, 11 + t);
        const torch::Tensor native = net->forward(obs);
        const torch::Tensor exported = module.forward({obs}).toTensor();
        REQUIRE(exported.sizes() == native.sizes());
        CHECK(max_diff(exported, native) <= 1e-5);
        CHECK(native.abs().max().item<double>() > 1e-3);  // a non-degenerate comparison
      }
    }
  }
}

TEST_CASE("Policy export: a wrong input shape raises an error naming the expected shape", "[models][export]") {
  Case c{"mamba", base("mamba", "mlp"), Shape{5, 5}};
  QNetwork net = perturbed(c, 4);
  torch::jit::Module module = mdqn::models::build_policy_module(*net);
  torch::NoGradGuard no_grad;
  CHECK_THROWS_WITH(module.forward({torch::zeros({2, 4, 5, 6})}),
                    Catch::Contains("obs_seq must have shape (B, T, 5, 5) with T = 4") &&
                        Catch::Contains("got [2, 4, 5, 6]"));
  CHECK_THROWS_WITH(module.forward({torch::zeros({2, 25})}), Catch::Contains("(B, T, 5, 5)"));
  CHECK_THROWS_WITH(module.forward({torch::zeros({2, 0, 5, 5})}), Catch::Contains("(B, T, 5, 5)"));
  Case tr{"transformer", base("transformer", "mlp"), Shape{3}};
  QNetwork tnet = perturbed(tr, 4);
  torch::jit::Module tmodule = mdqn::models::build_policy_module(*tnet);
  CHECK_THROWS_WITH(tmodule.forward({torch::zeros({1, 5, 3})}), Catch::Contains("1 <= T <= 4"));
}

TEST_CASE("Policy export: the file carries metadata and a sidecar the reloaded policy reproduces",
          "[models][export]") {
  mdqn::testing::TempDir dir;
  Case c{"lstm", base("lstm", "mlp"), Shape{5, 5}};
  QNetwork net = perturbed(c, 4);
  net->train();
  mdqn::models::PolicyInfo info;
  info.env_id = "highway-fast-v0";
  info.env_options = {{"vehicles_count", "20"}};
  info.action_names = {"LANE_LEFT", "IDLE", "LANE_RIGHT", "FASTER", "SLOWER"};
  info.mdqn_version = "9.9.9";
  const std::string path = (dir.path() / "policy.pt").string();
  const auto report = mdqn::models::export_policy(*net, info, path);
  CHECK(report.max_abs_diff <= 1e-5);
  CHECK(net->is_training());  // export evaluates in eval mode and restores the flag

  const std::string meta = mdqn::models::read_policy_metadata(path);
  CHECK_THAT(meta, Catch::Contains("\"env_id\": \"highway-fast-v0\""));
  CHECK_THAT(meta, Catch::Contains("\"env_options\": {\"vehicles_count\": \"20\"}"));
  CHECK_THAT(meta, Catch::Contains("\"obs_shape\": [5, 5]"));
  CHECK_THAT(meta, Catch::Contains("\"sequence_length\": 4"));
  CHECK_THAT(meta, Catch::Contains("\"num_actions\": 5"));
  CHECK_THAT(meta, Catch::Contains("\"LANE_LEFT\", \"IDLE\""));
  CHECK_THAT(meta, Catch::Contains("\"encoder\": \"lstm\""));
  CHECK_THAT(meta, Catch::Contains("\"mdqn_version\": \"9.9.9\""));
  CHECK_THAT(meta, Catch::Contains("\"libtorch_version\": \"" TORCH_VERSION "\""));

  std::ifstream f(report.check_path, std::ios::binary);
  const std::vector<char> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  REQUIRE_FALSE(bytes.empty());
  const auto check = torch::pickle_load(bytes).toGenericDict();
  const torch::Tensor obs = check.at("obs_seq").toTensor(), q = check.at("q_values").toTensor();
  CHECK(obs.sizes() == torch::IntArrayRef({4, 4, 5, 5}));
  CHECK(q.sizes() == torch::IntArrayRef({4, 5}));
  torch::jit::Module loaded = torch::jit::load(path);
  torch::NoGradGuard no_grad;
  CHECK(max_diff(loaded.forward({obs}).toTensor(), q) <= 1e-5);
  CHECK(max_diff(q, net->forward(obs)) == 0.0);  // eval mode == train mode here (no dropout)
  CHECK_THROWS_WITH(mdqn::models::read_policy_metadata((dir.path() / "missing.pt").string()),
                    Catch::Contains("cannot load policy"));
}
