#pragma once
// Scripted policies for `mdqn rollout` and baselines: random, noop, constant:K, and the
// env-provided heuristic controllers (LunarLander-v3's upstream heuristic).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "envs/env.h"
#include "envs/numpy_rng/numpy_rng.h"

namespace mdqn::experiments {

/// Chooses an action from an observation; stateful policies (random) keep their own generator.
class ScriptedPolicy {
 public:
  virtual ~ScriptedPolicy() = default;
  virtual int64_t act(const std::vector<float>& observation) = 0;
};

/// An env's heuristic controller: observation -> action.
using HeuristicFn = std::function<int64_t(const std::vector<float>&)>;

/// The heuristic that env `env_id` provides, or nullopt.
std::optional<HeuristicFn> heuristic_for(const std::string& env_id);
/// Ids of the envs that provide a heuristic, sorted.
std::vector<std::string> envs_with_heuristic();

/// Builds a policy from its spec for `env`:
///  - "random": uniform actions from numpy's default_rng(seed).integers(0, n), one draw per step,
///    the stream continuing across episodes (scripts/parity/*_upstream.py draw the same stream);
///  - "noop": always action 0;  - "constant:K": always action K, 0 <= K < n;
///  - "heuristic": the env's heuristic controller (see heuristic_for).
/// Throws std::invalid_argument naming the spec and what was expected.
std::unique_ptr<ScriptedPolicy> make_policy(const std::string& spec, const envs::Env& env, uint64_t seed);

}  // namespace mdqn::experiments
