// The learner's CUDA-graph update (run.cuda_graph, core/graphed_update.h) against the eager update:
// the same parameters and statistics after the same updates from the same weights, a new capture
// when the batch shape or a target parameter's storage changes, and the errors for a CPU device.
// The [cuda] cases return with a WARN on a machine without a GPU.
#include "tests/support/catch_torch.h"

#include <string>
#include <vector>

#include "core/experiment_config.h"
#include "core/learner.h"
#include "models/encoders/encoder_kind.h"

namespace {

using mdqn::core::Learner;
using mdqn::models::QNetwork;

const std::vector<int64_t> kObs{25};
constexpr int64_t kActions = 5;

// An online and a target network from seed 0 on `dev`.
std::pair<QNetwork, QNetwork> nets(const mdqn::core::ExperimentConfig& cfg, torch::Device dev) {
  torch::manual_seed(0);
  QNetwork online(cfg.model, kObs, kActions, cfg.agent.sequence_length);
  torch::manual_seed(0);
  QNetwork target(cfg.model, kObs, kActions, cfg.agent.sequence_length);
  online->to(dev), target->to(dev);
  return {online, target};
}

// Same update on both learners; their statistics must agree.
void update_both(Learner& eager, Learner& graphed, const mdqn::replay::Batch& b) {
  const auto ve = eager.update(b), vg = graphed.update(b);
  REQUIRE(ve.size() == vg.size());
  for (size_t m = 0; m < ve.size(); ++m) {
  const auto& se = ve[m];
  const auto& sg = vg[m];
  CHECK(sg.non_finite == se.non_finite);
  CHECK(sg.loss == Approx(se.loss).epsilon(1e-6));
  CHECK(sg.grad_norm == Approx(se.grad_norm).epsilon(1e-6));
  CHECK(sg.mean_q == Approx(se.mean_q).epsilon(1e-6));
  REQUIRE(sg.abs_td.size() == se.abs_td.size());
  for (size_t i = 0; i < se.abs_td.size(); ++i) CHECK(sg.abs_td[i] == Approx(se.abs_td[i]).margin(1e-6));
  }
}

}  // namespace

TEST_CASE("Learner: run.cuda_graph needs a CUDA device", "[core][learner]") {
  mdqn::core::ExperimentConfig cfg;
  auto [online, target] = nets(cfg, torch::kCPU);
  try {
    Learner l(cfg.agent, online, target, torch::kCPU, /*cuda_graph=*/true);
    FAIL("no error for cuda_graph on the CPU");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("run.cuda_graph: true needs run.device: cuda") != std::string::npos);
  }
}

TEST_CASE("Learner cuda: the CUDA-graph update gives the eager update's parameters and statistics",
          "[core][learner][cuda]") {
  if (!torch::cuda::is_available()) {
    WARN("no CUDA device: skipped");
    return;
  }
  REQUIRE(mdqn::core::GraphedUpdate::built());
  for (const std::string kind : mdqn::models::encoder_names()) {
    INFO("encoder " << kind);
    mdqn::core::ExperimentConfig cfg;
    cfg.model.encoder = kind;
    auto [eo, et] = nets(cfg, torch::kCUDA);
    auto [go, gt] = nets(cfg, torch::kCUDA);
    Learner eager(cfg.agent, eo, et, torch::kCUDA), graphed(cfg.agent, go, gt, torch::kCUDA, /*cuda_graph=*/true);
    const int64_t T = cfg.agent.sequence_length;
    torch::manual_seed(3);
    for (int i = 0; i < 5; ++i)
      update_both(eager, graphed, mdqn::replay::random_batch(64, T, kObs, kActions, torch::kCUDA, /*members=*/1));
    CHECK(graphed.graph_captures() == 1);
    CHECK(mdqn::models::max_parameter_difference(*eager.online(), *graphed.online()) <= 1e-6);

    // A batch of another size is captured anew.
    update_both(eager, graphed, mdqn::replay::random_batch(32, T, kObs, kActions, torch::kCUDA, /*members=*/1));
    CHECK(graphed.graph_captures() == 2);
    // A target network whose parameters got new storage (as a checkpoint load gives) is too: the
    // graph must not keep reading the old addresses.
    eager.sync_target(), graphed.sync_target();
    for (Learner* l : {&eager, &graphed})
      for (auto& p : l->target()->parameters()) p.set_data(p.detach().clone());
    update_both(eager, graphed, mdqn::replay::random_batch(32, T, kObs, kActions, torch::kCUDA, /*members=*/1));
    CHECK(graphed.graph_captures() == 3);
    CHECK(mdqn::models::max_parameter_difference(*eager.online(), *graphed.online()) <= 1e-6);
  }
}
