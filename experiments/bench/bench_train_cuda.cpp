// `mdqn bench train-cuda`: DQN updates per second on the GPU for each encoder (batch 64, T 8, the
// highway preset network, the observation shape and actions of --env), the eager update against the
// same update replayed from a CUDA graph (run.cuda_graph, core/graphed_update.h), side by side in
// alternating rounds; and how far the two learners' parameters are apart after the same updates from
// the same weights.
#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "core/experiment_config.h"
#include "core/learner.h"
#include "envs/registry.h"
#include "experiments/bench/benchmarks.h"
#include "models/encoders/encoder_kind.h"

namespace mdqn::experiments {

namespace {

// Updates per second over n updates, the device synchronised at the end.
double rate(int64_t n, core::Learner& l, const replay::Batch& b) {
  return 1000.0 / cuda_ms_per_call(static_cast<int>(n), [&] { l.update(b); });
}

}  // namespace

std::vector<BenchReport> bench_train_cuda(const BenchOptions& o) {
  const std::string env_id = o.env.empty() ? "highway-fast-v0" : o.env;
  BenchReport r;
  r.title = "DQN updates on CUDA: eager vs CUDA-graph update (" + env_id +
            " shapes, batch 64, T 8, highway preset network)";
  // Made first, so that a bad --env is reported on a machine without a GPU too. Only its shapes are
  // used: the batches are random (below), and no env runs here.
  const std::unique_ptr<envs::Env> env = envs::make(env_id);
  const std::vector<int64_t> obs_shape = env->observation_shape();
  const int64_t A = env->num_actions();
  if (!torch::cuda::is_available()) {
    r.notes.push_back("no CUDA device: nothing measured");
    return {r};
  }
  r.notes.push_back(
      "update = online fwd on s_t + target fwd on s_t+1 (FSSR) + Huber*IS + backward + clip + AdamW, "
      "then one host copy of the checks, loss and |td|; random batch of the env's observation shape");
  std::vector<std::string> kinds = models::encoder_names();
  if (!o.model.empty()) kinds = {o.model};
  const int rounds = o.quick ? 3 : std::max(3, repeats_or(o, 20) / 2);
  const int64_t n = o.quick ? 10 : 50;
  for (const std::string& kind : kinds) {
    core::ExperimentConfig cfg;
    cfg.model.encoder = kind;
    const int64_t T = cfg.agent.sequence_length, B = cfg.agent.batch_size;
    // Two learners from the same weights: one eager, one replaying the graph. The batches have random
    // contents: the update's cost does not depend on the values, and no env runs on the GPU.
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
    for (int i = 0; i < 8; ++i) batches.push_back(replay::random_batch(B, T, obs_shape, A, torch::kCUDA, /*members=*/1));
    // Parity first, from the common initial weights: the same 8 updates on both.
    double loss_gap = 0;
    for (const replay::Batch& b : batches) {
      const core::UpdateStats se = eager.update(b)[0], sg = graphed.update(b)[0];
      loss_gap = std::max(loss_gap, std::abs(se.loss - sg.loss));
    }
    const double pdiff = models::max_parameter_difference(*eager.online(), *graphed.online());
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
