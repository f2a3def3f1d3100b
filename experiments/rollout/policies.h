#pragma once
// Scripted policies for `mdqn rollout` and baselines: random, noop, constant:K, and the
// env-provided heuristic controllers (Env::heuristic_action, e.g. LunarLander-v3's upstream heuristic).
#include <cstdint>
#include <memory>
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

/// Ids of the registered envs that provide a heuristic (Env::has_heuristic), sorted. Each env is
/// made once with its default options to ask; one that cannot be made here is left out.
std::vector<std::string> envs_with_heuristic();

/// Builds a policy from its spec for `env`:
///  - "random": uniform actions from numpy's default_rng(seed).integers(0, n), one draw per step,
///    the stream continuing across episodes (scripts/parity/*_upstream.py draw the same stream);
///  - "noop": always action 0;  - "constant:K": always action K, 0 <= K < n;
///  - "heuristic": the env's heuristic controller (Env::heuristic_action); this policy keeps a
///    reference to `env`, which must outlive it.
/// Throws std::invalid_argument naming the spec and what was expected.
std::unique_ptr<ScriptedPolicy> make_policy(const std::string& spec, const envs::Env& env, uint64_t seed);

}  // namespace mdqn::experiments
