#include "core/evaluation.h"

#include <limits>
#include <memory>

#include "core/episode_loop.h"
#include "envs/registry.h"

namespace mdqn::core {

uint64_t episode_seed(uint64_t seed, uint64_t stream, uint64_t k) {
  uint64_t z = seed * 0x9E3779B97F4A7C15ULL + stream * 0xD1B54A32D192ED03ULL + k + 1;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return (z ^ (z >> 31)) & ((1ULL << 53) - 1);  // keep seeds exact in JSON and Python
}

namespace {

// One member's evaluation episodes, stepped by the caller.
struct EvalEpisodes {
  std::unique_ptr<envs::Env> env;
  EpisodeLoop loop;
  uint64_t seed = 0;
  int64_t done = 0;  // finished episodes
  // Every step's reward in order over all episodes: summing per-episode returns would round differently.
  double total = 0;

  explicit EvalEpisodes(const ExperimentConfig& cfg)
      : env(envs::make(cfg.env.id, cfg.env.options)),
        loop(*env, cfg.agent.sequence_length, cfg.replay.padding == "zero"),
        seed(static_cast<uint64_t>(cfg.run.seed)) {
    loop.begin(episode_seed(seed, kEvalStream, 0));
  }
  void step(int64_t action, int64_t episodes) {
    total += loop.step(action).reward;
    if (!loop.running() && ++done < episodes) loop.begin(episode_seed(seed, kEvalStream, static_cast<uint64_t>(done)));
  }
};

}  // namespace

std::vector<double> evaluate_population(const std::vector<const ExperimentConfig*>& configs, GreedyActor& actor,
                                        models::QNetwork& net, int64_t episodes, WorkerPool* pool) {
  const size_t P = configs.size();
  if (episodes <= 0) return std::vector<double>(P, std::numeric_limits<double>::quiet_NaN());
  const bool was_training = net->is_training();
  net->eval();
  std::vector<std::unique_ptr<EvalEpisodes>> runs;
  for (const ExperimentConfig* c : configs) runs.push_back(std::make_unique<EvalEpisodes>(*c));
  std::vector<const std::vector<float>*> windows;
  for (const auto& r : runs) windows.push_back(&r->loop.window());
  for (;;) {
    bool running = false;
    for (const auto& r : runs) running = running || r->done < episodes;
    if (!running) break;
    // Members that finished early still fill their row of the batch; their actions are dropped.
    const std::vector<int64_t> actions = actor.act(windows);
    const auto step = [&](int64_t m) {
      if (runs[m]->done < episodes) runs[m]->step(actions[m], episodes);
    };
    if (pool) {
      pool->run(static_cast<int64_t>(P), step);
    } else {
      for (size_t m = 0; m < P; ++m) step(static_cast<int64_t>(m));
    }
  }
  if (was_training) net->train();
  std::vector<double> means;
  for (const auto& r : runs) means.push_back(r->total / static_cast<double>(episodes));
  return means;
}

double evaluate(const ExperimentConfig& cfg, models::QNetwork& net, int64_t episodes, uint64_t seed,
                const torch::Device& device) {
  ExperimentConfig c = cfg;
  c.run.seed = static_cast<int64_t>(seed);
  GreedyActor actor(net, device, /*cuda_graph=*/false);
  return evaluate_population({&c}, actor, net, episodes)[0];
}

double evaluate_policy(const ExperimentConfig& cfg, const ActionChooser& policy, int64_t episodes, uint64_t seed) {
  if (episodes <= 0) return std::numeric_limits<double>::quiet_NaN();
  ExperimentConfig c = cfg;
  c.run.seed = static_cast<int64_t>(seed);
  EvalEpisodes run(c);
  while (run.done < episodes) run.step(policy(run.loop.window()), episodes);
  return run.total / static_cast<double>(episodes);
}

}  // namespace mdqn::core
