#pragma once
// Helpers shared by the LunarLander-v3 tests: shaping from a double state, and episode rollouts.
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <vector>

#include "envs/lunar_lander/lunar_heuristic.h"
#include "envs/lunar_lander/lunar_lander.h"
#include "envs/numpy_rng/numpy_rng.h"

namespace mdqn::testing {

/// Upstream's reward shaping, recomputed independently of the env.
inline double lunar_shaping(const std::array<double, 8>& s) {
  return -100 * std::sqrt(s[0] * s[0] + s[1] * s[1]) - 100 * std::sqrt(s[2] * s[2] + s[3] * s[3]) -
         100 * std::abs(s[4]) + 10 * s[6] + 10 * s[7];
}

/// One finished episode.
struct LunarEpisode {
  double ret = 0.0;
  int64_t length = 0;
  double last_reward = 0.0;
  bool terminated = false;
  bool truncated = false;
  std::vector<float> last_obs;
};

enum class LunarPolicy { kHeuristic, kRandom, kNoop };

/// Runs one episode from reset(seed). The random policy draws integers(0, 4) from `action_rng`
/// (as scripts/parity/lunar_upstream.py does with numpy).
inline LunarEpisode lunar_episode(envs::LunarLander& env, uint64_t seed, LunarPolicy policy, envs::NumpyRng* action_rng) {
  LunarEpisode e;
  std::vector<float> obs = env.reset(seed);
  while (true) {
    int64_t a = 0;
    if (policy == LunarPolicy::kHeuristic) a = envs::lunar::heuristic_action(obs);
    if (policy == LunarPolicy::kRandom) a = action_rng->integers(0, 4);
    envs::StepResult r = env.step(a);
    e.ret += r.reward;
    ++e.length;
    obs = std::move(r.observation);
    if (r.terminated || r.truncated) {
      e.last_reward = r.reward;
      e.terminated = r.terminated;
      e.truncated = r.truncated;
      e.last_obs = obs;
      return e;
    }
  }
}

}  // namespace mdqn::testing
