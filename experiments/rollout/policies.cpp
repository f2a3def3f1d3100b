// Scripted policies of `mdqn rollout`; heuristics are the envs' own (Env::heuristic_action).
#include "experiments/rollout/policies.h"

#include <optional>
#include <stdexcept>

#include "core/run_labels.h"
#include "envs/registry.h"

namespace mdqn::experiments {

namespace {

class RandomPolicy : public ScriptedPolicy {
 public:
  RandomPolicy(int64_t n, uint64_t seed) : n_(n), rng_(seed) {}
  int64_t act(const std::vector<float>&) override { return rng_.integers(0, n_); }

 private:
  int64_t n_;
  envs::NumpyRng rng_;
};

class ConstantPolicy : public ScriptedPolicy {
 public:
  explicit ConstantPolicy(int64_t a) : a_(a) {}
  int64_t act(const std::vector<float>&) override { return a_; }

 private:
  int64_t a_;
};

class HeuristicPolicy : public ScriptedPolicy {
 public:
  explicit HeuristicPolicy(const envs::Env& env) : env_(env) {}
  int64_t act(const std::vector<float>& obs) override { return env_.heuristic_action(obs); }

 private:
  const envs::Env& env_;
};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s.empty() ? "(none)" : s;
}

}  // namespace

std::vector<std::string> envs_with_heuristic() {
  std::vector<std::string> ids;
  for (const std::string& id : envs::registered_ids()) {
    try {
      if (envs::make(id)->has_heuristic()) ids.push_back(id);
    } catch (const std::exception&) {
    }
  }
  return ids;
}

std::unique_ptr<ScriptedPolicy> make_policy(const std::string& spec, const envs::Env& env, uint64_t seed) {
  const int64_t n = env.num_actions();
  if (const std::optional<core::BaselinePolicy> p = core::as_baseline_policy(spec)) {
    if (p->kind == core::BaselinePolicy::Kind::kRandom) return std::make_unique<RandomPolicy>(n, seed);
    if (p->action < n) return std::make_unique<ConstantPolicy>(p->action);
  }
  if (spec == "noop") return std::make_unique<ConstantPolicy>(0);
  if (spec == "heuristic") {
    if (!env.has_heuristic())
      throw std::invalid_argument("--policy heuristic: env '" + env.id() + "' provides no heuristic; envs with one: " +
                                  join(envs_with_heuristic()));
    return std::make_unique<HeuristicPolicy>(env);
  }
  const std::string prefix = "constant:";
  if (spec.compare(0, prefix.size(), prefix) == 0)
    throw std::invalid_argument("--policy " + spec + ": expected constant:K with K an integer in [0, " +
                                std::to_string(n - 1) + "] for " + env.id() + ", got '" + spec.substr(prefix.size()) +
                                "'");
  throw std::invalid_argument("--policy: expected random, noop, constant:K or heuristic, got '" + spec + "'");
}

}  // namespace mdqn::experiments
