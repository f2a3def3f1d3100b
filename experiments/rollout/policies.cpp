// Scripted policies of `mdqn rollout`; heuristics are looked up by env id (one line per env).
#include "experiments/rollout/policies.h"

#include <map>
#include <stdexcept>

#include "envs/lunar_lander/lunar_heuristic.h"

namespace mdqn::experiments {

namespace {

const std::map<std::string, HeuristicFn>& heuristics() {
  static const std::map<std::string, HeuristicFn> table = {
      {"LunarLander-v3", envs::lunar::heuristic_action},
  };
  return table;
}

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
  explicit HeuristicPolicy(HeuristicFn f) : f_(std::move(f)) {}
  int64_t act(const std::vector<float>& obs) override { return f_(obs); }

 private:
  HeuristicFn f_;
};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
  return s.empty() ? "(none)" : s;
}

}  // namespace

std::optional<HeuristicFn> heuristic_for(const std::string& env_id) {
  const auto it = heuristics().find(env_id);
  if (it == heuristics().end()) return std::nullopt;
  return it->second;
}

std::vector<std::string> envs_with_heuristic() {
  std::vector<std::string> ids;
  for (const auto& kv : heuristics()) ids.push_back(kv.first);
  return ids;
}

std::unique_ptr<ScriptedPolicy> make_policy(const std::string& spec, const envs::Env& env, uint64_t seed) {
  const int64_t n = env.num_actions();
  if (spec == "random") return std::make_unique<RandomPolicy>(n, seed);
  if (spec == "noop") return std::make_unique<ConstantPolicy>(0);
  if (spec == "heuristic") {
    auto h = heuristic_for(env.id());
    if (!h)
      throw std::invalid_argument("--policy heuristic: env '" + env.id() + "' provides no heuristic; envs with one: " +
                                  join(envs_with_heuristic()));
    return std::make_unique<HeuristicPolicy>(*h);
  }
  const std::string prefix = "constant:";
  if (spec.compare(0, prefix.size(), prefix) == 0) {
    const std::string k = spec.substr(prefix.size());
    size_t used = 0;
    int64_t a = -1;
    try {
      a = std::stoll(k, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (k.empty() || used != k.size() || a < 0 || a >= n)
      throw std::invalid_argument("--policy " + spec + ": expected constant:K with K an integer in [0, " +
                                  std::to_string(n - 1) + "] for " + env.id() + ", got '" + k + "'");
    return std::make_unique<ConstantPolicy>(a);
  }
  throw std::invalid_argument("--policy: expected random, noop, constant:K or heuristic, got '" + spec + "'");
}

}  // namespace mdqn::experiments
