// `mdqn bench train-cuda`: DQN updates per second on the GPU for each encoder (batch 64, T 8, the
// highway preset network), the eager update against the same update replayed from a CUDA graph
// (run.cuda_graph, core/graphed_update.h), side by side in alternating rounds; and how far the two
// learners' parameters are apart after the same updates from the same weights.
#include <algorithm>
#include <chrono>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "core/experiment_config.h"
#include "core/learner.h"
#include "experiments/bench/benchmarks.h"

namespace mdqn::experiments {

namespace {

// A batch of the highway observation shape with random contents: the update's cost does not
// depend on the values, and no env or replay buffer runs on the GPU.
replay::Batch random_batch(int64_t B, int64_t T, const std::vector<int64_t>& obs_shape, int64_t A) {
  const auto o = torch::TensorOptions().device(torch::kCUDA);
  std::vector<int64_t> sh{B, T};
  sh.insert(sh.end(), obs_shape.begin(), obs_shape.end());
  replay::Batch b;
  b.obs = torch::randn(sh, o);
  b.next_obs = torch::randn(sh, o);
  b.actions = torch::randint(0, A, {B}, o.dtype(torch::kInt64));
  b.rewards = torch::rand({B}, o);
  b.bootstrap = torch::full({B}, 0.8, o);
  b.weights = torch::rand({B}, o) * 0.5 + 0.5;
  return b;
}

double max_param_diff(models::QNetwork& a, models::QNetwork& b) {
  double d = 0;
  const auto pa = a->parameters(), pb = b->parameters();
  for (size_t i = 0; i < pa.size(); ++i) d = std::max(d, (pa[i] - pb[i]).abs().max().item<double>());
  return d;
}

// Updates per second over n updates, the device synchronised at the end.
double rate(int64_t n, core::Learner& l, const replay::Batch& b) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int64_t i = 0; i < n; ++i) l.update(b);
  torch::cuda::synchronize();
  return static_cast<double>(n) / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::vector<BenchReport> bench_train_cuda(const BenchOptions& o) {
  BenchReport r;
  r.title = "DQN updates on CUDA: eager vs CUDA-graph update (batch 64, T 8, highway preset network)";
  if (!torch::cuda::is_available()) {
    r.notes.push_back("no CUDA device: nothing measured");
    return {r};
  }
  r.notes.push_back("update = online fwd on s_t + target fwd on s_t+1 (FSSR) + Huber*IS + backward + clip + AdamW, "
                    "then one host copy of the checks, loss and |td|; random batch of the highway shape");
  std::vector<std::string> kinds = {"dqn", "lstm", "transformer", "mamba"};
  if (!o.model.empty()) kinds = {o.model};
  const int rounds = o.quick ? 3 : std::max(3, o.repeats / 2);
  const int64_t n = o.quick ? 10 : 50;
  const std::vector<int64_t> obs_shape{25};  // highway-fast-v0: 5 vehicles x 5 features
  const int64_t A = 5;
  for (const std::string& kind : kinds) {
    core::ExperimentConfig cfg;
    cfg.model.encoder = kind;
    const int64_t T = cfg.agent.sequence_length, B = cfg.agent.batch_size;
    // Two learners from the same weights: one eager, one replaying the graph.
    std::vector<models::QNetwork> nets;
    for (int i = 0; i < 4; ++i) {
      torch::manual_seed(0);
      nets.emplace_back(cfg.model, obs_shape, A, T);
      nets.back()->to(torch::kCUDA);
    }
    core::Learner eager(cfg.agent, nets[0], nets[1], torch::kCUDA);
    core::Learner graphed(cfg.agent, nets[2], nets[3], torch::kCUDA, /*cuda_graph=*/true);
    torch::manual_seed(1);
    std::vector<replay::Batch> batches;
    for (int i = 0; i < 8; ++i) batches.push_back(random_batch(B, T, obs_shape, A));
    // Parity first, from the common initial weights: the same 8 updates on both.
    double loss_gap = 0;
    for (const replay::Batch& b : batches) {
      const core::UpdateStats se = eager.update(b), sg = graphed.update(b);
      loss_gap = std::max(loss_gap, std::abs(se.loss - sg.loss));
    }
    const double pdiff = max_param_diff(eager.online(), graphed.online());
    std::ostringstream note;
    note << kind << ": after 8 identical updates, max |param eager - graph| = " << pdiff
         << ", max |loss gap| = " << loss_gap << ", graph captures = " << graphed.graph_captures();
    r.notes.push_back(note.str());
    std::vector<double> re, rg;
    rate(3, eager, batches[0]), rate(3, graphed, batches[0]);  // warm-up
    for (int i = 0; i < rounds; ++i) {
      re.push_back(rate(n, eager, batches[i % batches.size()]));
      rg.push_back(rate(n, graphed, batches[i % batches.size()]));
    }
    const BenchRow a = summary_row(kind + ": updates/s, eager", re, "/s");
    const BenchRow g = summary_row(kind + ": updates/s, CUDA graph", rg, "/s");
    r.rows.push_back(a);
    r.rows.push_back(g);
    r.ratios.push_back({kind + ": CUDA graph / eager updates/s", g.median / a.median, "", true});
  }
  return {r};
}

}  // namespace mdqn::experiments
