#pragma once
// Greedy evaluation of trained networks on fresh env instances, with episode seeds disjoint from
// the training episodes'. A population's members are evaluated together: each on its own envs and
// seeds, all members' greedy actions from one batched forward per step.
#include <cstdint>
#include <vector>

#include <torch/torch.h>

#include "core/agent_config.h"
#include "core/episode_loop.h"
#include "core/greedy_actor.h"
#include "core/worker_pool.h"
#include "models/q_network.h"

namespace mdqn::core {

/// Seed of episode `k` of a run with base seed `seed` (splitmix64 mixing; `stream` separates train/eval).
uint64_t episode_seed(uint64_t seed, uint64_t stream, uint64_t k);
inline constexpr uint64_t kTrainStream = 0, kEvalStream = 1;

/// Mean return of `episodes` greedy episodes per member: member m runs on its own env of
/// configs[m]'s env with episode seeds from configs[m].run.seed, acting by `actor`'s argmax for its
/// window. `net` (the actor's network) is put in eval mode meanwhile; the envs step on `pool` when
/// given. NaN when episodes <= 0.
std::vector<double> evaluate_population(const std::vector<const ExperimentConfig*>& configs, GreedyActor& actor,
                                        models::QNetwork& net, int64_t episodes, WorkerPool* pool = nullptr);

/// Greedy evaluation of a one-member network: mean return of `episodes` episodes of its argmax
/// policy on a fresh env instance (seeds derived from `seed`).
double evaluate(const ExperimentConfig& cfg, models::QNetwork& net, int64_t episodes, uint64_t seed,
                const torch::Device& device);

/// Same with any policy of the sequence window (T * obs floats, oldest first) -> action.
double evaluate_policy(const ExperimentConfig& cfg, const ActionChooser& policy, int64_t episodes, uint64_t seed);

}  // namespace mdqn::core
