// A population learner of P = 3 members (different seeds and gradient clips) against three single
// learners on the same replay data, for every encoder and for the Atari (Nature CNN) embedding:
// initial weights, per-update losses, gradient norms and TD errors, and the parameters after 50
// updates must agree: on the CPU they are bit for bit equal in every case (the 1e-5 relative bound is
// checked too, and reported). A member that turns non-finite is named alone while the others keep
// training as their single runs do.
#include "tests/support/catch_torch.h"

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/agent_config.h"
#include "core/learner.h"
#include "replay/replay_buffer.h"
#include "models/mamba_block.h"
#include "models/encoders/transformer.h"
#include "models/encoders/encoder_kind.h"

namespace {

using mdqn::core::Learner;
using mdqn::core::UpdateStats;
using mdqn::models::QNetwork;
using mdqn::models::QNetworkConfig;

struct Case {
  std::string name;
  QNetworkConfig model;
  std::vector<int64_t> obs;
  int64_t T;
  bool pixels;
};

std::vector<Case> cases() {
  std::vector<Case> out;
  for (const std::string enc : mdqn::models::encoder_names()) {
    QNetworkConfig m;
    m.encoder = enc;
    m.d_model = 32;
    m.embedding.hidden = {48};
    m.options<mdqn::models::MambaConfig>().d_state = 8;
    m.options<mdqn::models::TransformerConfig>().n_heads = 4;
    m.head_hidden = {16};
    out.push_back({enc, m, {25}, 6, false});
  }
  QNetworkConfig cnn;
  cnn.encoder = "mamba";
  cnn.d_model = 32;
  cnn.options<mdqn::models::MambaConfig>().d_state = 8;
  cnn.embedding.kind = "nature_cnn";
  out.push_back({"nature_cnn+mamba", cnn, {2, 44, 44}, 3, true});
  return out;
}

const std::vector<uint64_t> kSeeds{11, 22, 33};
const std::vector<double> kClips{0.1, 0.5, 0.0};  // the last member is not clipped
constexpr int64_t kActions = 4, kBatch = 8, kUpdates = 50;

mdqn::replay::Batch member_batch(const Case& c, int64_t update, size_t m) {
  torch::manual_seed(1000 * update + static_cast<int64_t>(m));
  mdqn::replay::Batch b = mdqn::replay::random_batch(kBatch, c.T, c.obs, kActions, torch::kCPU, /*members=*/1);
  if (c.pixels) {
    b.obs = torch::randint(0, 256, b.obs.sizes(), torch::kUInt8);
    b.next_obs = torch::randint(0, 256, b.next_obs.sizes(), torch::kUInt8);
  }
  return b;
}

mdqn::replay::Batch stack(const std::vector<mdqn::replay::Batch>& parts) {
  auto cat = [&](torch::Tensor mdqn::replay::Batch::*field) {
    std::vector<torch::Tensor> ts;
    for (const auto& p : parts) ts.push_back(p.*field);
    return torch::cat(ts, 0);
  };
  mdqn::replay::Batch b;
  b.obs = cat(&mdqn::replay::Batch::obs);
  b.next_obs = cat(&mdqn::replay::Batch::next_obs);
  b.actions = cat(&mdqn::replay::Batch::actions);
  b.rewards = cat(&mdqn::replay::Batch::rewards);
  b.bootstrap = cat(&mdqn::replay::Batch::bootstrap);
  b.weights = cat(&mdqn::replay::Batch::weights);
  return b;
}

double relative(double a, double b) { return std::abs(a - b) / std::max(std::abs(b), 1e-12); }

// max |pop member m - single| / max |single| over every parameter.
double parameter_gap(const QNetwork& pop, int64_t m, const QNetwork& single, bool* bitwise) {
  const auto a = pop->named_parameters(), b = single->named_parameters();
  double gap = 0;
  for (const auto& item : b) {
    const torch::Tensor x = a[item.key()].select(0, m), y = item.value().select(0, 0);
    if (!torch::equal(x, y)) *bitwise = false;
    const double scale = std::max(y.abs().max().item<double>(), 1e-12);
    gap = std::max(gap, (x - y).abs().max().item<double>() / scale);
  }
  return gap;
}

struct Learners {
  QNetwork pop_online{nullptr}, pop_target{nullptr};
  std::vector<QNetwork> online, target;
  std::unique_ptr<Learner> pop;
  std::vector<std::unique_ptr<Learner>> single;
};

Learners build(const Case& c, const mdqn::core::AgentConfig& agent) {
  Learners l;
  l.pop_online = mdqn::models::make_population_network(c.model, c.obs, kActions, c.T, kSeeds);
  l.pop_target = QNetwork(c.model, c.obs, kActions, c.T, static_cast<int64_t>(kSeeds.size()));
  mdqn::models::copy_parameters(*l.pop_online, *l.pop_target);
  l.pop = std::make_unique<Learner>(agent, kClips, l.pop_online, l.pop_target, torch::kCPU);
  for (size_t m = 0; m < kSeeds.size(); ++m) {
    torch::manual_seed(kSeeds[m]);
    l.online.emplace_back(c.model, c.obs, kActions, c.T);
    l.target.emplace_back(c.model, c.obs, kActions, c.T);
    mdqn::models::copy_parameters(*l.online[m], *l.target[m]);
    mdqn::core::AgentConfig a = agent;
    a.grad_clip = kClips[m];
    l.single.push_back(std::make_unique<Learner>(a, l.online[m], l.target[m], torch::kCPU));
  }
  return l;
}

}  // namespace

TEST_CASE("Population learner: P = 3 members train exactly as three single runs", "[core][population]") {
  mdqn::core::AgentConfig agent;
  agent.lr = 3e-3;  // large enough that the clips bind and the members diverge from their start
  for (const Case& c : cases()) {
    DYNAMIC_SECTION(c.name) {
      Learners l = build(c, agent);
      bool bitwise = true;
      for (size_t m = 0; m < kSeeds.size(); ++m) {
        bool init_equal = true;
        CHECK(parameter_gap(l.pop_online, static_cast<int64_t>(m), l.online[m], &init_equal) == 0.0);
        CHECK(init_equal);  // member m starts as the single run of its seed
      }
      double worst_loss = 0;
      for (int64_t u = 0; u < kUpdates; ++u) {
        std::vector<mdqn::replay::Batch> parts;
        for (size_t m = 0; m < kSeeds.size(); ++m) parts.push_back(member_batch(c, u, m));
        const std::vector<UpdateStats> ps = l.pop->update(stack(parts));
        REQUIRE(ps.size() == kSeeds.size());
        for (size_t m = 0; m < kSeeds.size(); ++m) {
          const UpdateStats s = l.single[m]->update(parts[m])[0];
          REQUIRE(ps[m].non_finite.empty());
          worst_loss = std::max({worst_loss, relative(ps[m].loss, s.loss), relative(ps[m].grad_norm, s.grad_norm)});
          if (ps[m].loss != s.loss || ps[m].grad_norm != s.grad_norm || ps[m].abs_td != s.abs_td) bitwise = false;
        }
        if (u % 10 == 9) {
          l.pop->sync_target();
          for (auto& s : l.single) s->sync_target();
        }
      }
      double worst_param = 0;
      for (size_t m = 0; m < kSeeds.size(); ++m)
        worst_param = std::max(worst_param, parameter_gap(l.pop_online, static_cast<int64_t>(m), l.online[m], &bitwise));
      INFO("largest relative difference: losses / norms " << worst_loss << ", parameters " << worst_param);
      CHECK(worst_loss <= 1e-5);
      CHECK(worst_param <= 1e-5);
      CHECK(bitwise);
      // The members really differ: different seeds, and clips that bind differently.
      CHECK_FALSE(torch::equal(l.pop_online->parameters()[0].select(0, 0), l.pop_online->parameters()[0].select(0, 2)));
    }
  }
}

TEST_CASE("Population learner: a non-finite member is named alone and the others train on", "[core][population]") {
  mdqn::core::AgentConfig agent;
  const Case c = cases()[0];
  Learners l = build(c, agent);
  for (int64_t u = 0; u < 12; ++u) {
    if (u == 5) {
      torch::NoGradGuard no_grad;
      l.pop_online->parameters()[0].select(0, 1).view(-1)[0] = std::numeric_limits<float>::quiet_NaN();
    }
    std::vector<mdqn::replay::Batch> parts;
    for (size_t m = 0; m < kSeeds.size(); ++m) parts.push_back(member_batch(c, u, m));
    const std::vector<UpdateStats> ps = l.pop->update(stack(parts));
    CHECK(ps[1].non_finite == (u >= 5 ? "Q-values" : ""));
    for (size_t m : {size_t{0}, size_t{2}}) {
      const UpdateStats s = l.single[m]->update(parts[m])[0];
      CHECK(ps[m].non_finite.empty());
      CHECK(ps[m].loss == s.loss);
    }
  }
  for (int64_t m : {0, 2}) {
    bool bitwise = true;
    CHECK(parameter_gap(l.pop_online, m, l.online[static_cast<size_t>(m)], &bitwise) == 0.0);
  }
}

TEST_CASE("Population learner: member counts must agree", "[core][population]") {
  mdqn::core::AgentConfig agent;
  const Case c = cases()[0];
  QNetwork online = mdqn::models::make_population_network(c.model, c.obs, kActions, c.T, kSeeds);
  QNetwork target(c.model, c.obs, kActions, c.T, 2);
  CHECK_THROWS_WITH(Learner(agent, kClips, online, target, torch::kCPU), Catch::Contains("the target 2"));
  QNetwork target3(c.model, c.obs, kActions, c.T, 3);
  CHECK_THROWS_WITH(Learner(agent, {0.5}, online, target3, torch::kCPU), Catch::Contains("1 grad_clip values"));
}

// On a GPU the batched kernels of a population may sum in another order than P separate calls, so
// members agree with their single runs to float rounding, not bit for bit: the case reports the
// largest relative gaps after 20 updates and bounds them. The population's CUDA-graph update must
// give its eager update's numbers to the same rounding. cuDNN convolutions run in TF32 (LibTorch's
// default for them) and pick their algorithms per call, so the CNN case gets a TF32-sized bound.
TEST_CASE("Population learner cuda: members match single runs, the graphed update the eager one",
          "[core][population][cuda]") {
  if (!torch::cuda::is_available()) {
    WARN("no CUDA device: skipped");
    return;
  }
  mdqn::core::AgentConfig agent;
  agent.lr = 1e-3;
  for (const Case& c : cases()) {
    DYNAMIC_SECTION(c.name) {
      Learners l = build(c, agent);
      // Move everything to the GPU: fresh learners over the moved networks.
      l.pop_online->to(torch::kCUDA), l.pop_target->to(torch::kCUDA);
      l.pop = std::make_unique<Learner>(agent, kClips, l.pop_online, l.pop_target, torch::kCUDA);
      QNetwork go = mdqn::models::make_population_network(c.model, c.obs, kActions, c.T, kSeeds);
      QNetwork gt(c.model, c.obs, kActions, c.T, static_cast<int64_t>(kSeeds.size()));
      mdqn::models::copy_parameters(*go, *gt);
      go->to(torch::kCUDA), gt->to(torch::kCUDA);
      Learner graphed(agent, kClips, go, gt, torch::kCUDA, /*cuda_graph=*/true);
      for (size_t m = 0; m < kSeeds.size(); ++m) {
        l.online[m]->to(torch::kCUDA), l.target[m]->to(torch::kCUDA);
        mdqn::core::AgentConfig a = agent;
        a.grad_clip = kClips[m];
        l.single[m] = std::make_unique<Learner>(a, l.online[m], l.target[m], torch::kCUDA);
      }
      double gap_single = 0, gap_graph = 0;
      for (int64_t u = 0; u < 20; ++u) {
        std::vector<mdqn::replay::Batch> parts;
        for (size_t m = 0; m < kSeeds.size(); ++m) {
          mdqn::replay::Batch b = member_batch(c, u, m);
          for (torch::Tensor* t : {&b.obs, &b.next_obs, &b.actions, &b.rewards, &b.bootstrap, &b.weights})
            *t = t->to(torch::kCUDA);
          parts.push_back(b);
        }
        const mdqn::replay::Batch all = stack(parts);
        const std::vector<UpdateStats> ps = l.pop->update(all), gs = graphed.update(all);
        for (size_t m = 0; m < kSeeds.size(); ++m) {
          const UpdateStats s = l.single[m]->update(parts[m])[0];
          REQUIRE(ps[m].non_finite.empty());
          gap_single = std::max(gap_single, relative(ps[m].loss, s.loss));
          gap_graph = std::max(gap_graph, relative(gs[m].loss, ps[m].loss));
        }
      }
      WARN(c.name << ": largest relative loss gap over 20 updates: population vs single runs " << gap_single
                  << ", CUDA graph vs eager " << gap_graph);
      const double bound = c.pixels ? 2e-2 : 1e-4;
      CHECK(gap_single <= bound);
      CHECK(gap_graph <= bound);
      CHECK(graphed.graph_captures() == 1);
    }
  }
}
