#pragma once
// The environment contract (architecture.md §3.2): Gymnasium semantics, upstream ids, float32
// observations flattened row-major in the upstream's units. envs/ does not link LibTorch.
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace mdqn::envs {

/// Result of one agent step. `terminated`: the MDP ended (crash, landing); `truncated`: a time
/// limit cut the episode (the observation is still a valid state to bootstrap from).
struct StepResult {
  std::vector<float> observation;
  double reward = 0.0;
  bool terminated = false;
  bool truncated = false;
};

class Env {
 public:
  virtual ~Env() = default;
  virtual std::string id() const = 0;                          ///< e.g. "LunarLander-v3"
  virtual std::vector<int64_t> observation_shape() const = 0;  ///< {8}, {5,5}, {210,160,3}
  virtual int64_t num_actions() const = 0;
  /// Human-readable action names, index = action id (default: "0", "1", ...).
  virtual std::vector<std::string> action_names() const;
  /// Starts an episode; the same seed gives the same episode.
  virtual std::vector<float> reset(uint64_t seed) = 0;
  /// Advances one agent step; an action outside [0, num_actions) throws std::invalid_argument.
  virtual StepResult step(int64_t action) = 0;
};

/// Upstream-named env options (highway-env's `vehicles_count`, ...) as scalar text.
using EnvOptions = std::map<std::string, std::string>;

/// One invalid option: the key and what was wrong ("expected an integer >= 1, got 'x'").
struct OptionIssue {
  std::string key;
  std::string message;
};

/// Thrown by envs::make for bad options; carries every issue so the config layer can add file:line.
class EnvOptionError : public std::invalid_argument {
 public:
  EnvOptionError(const std::string& env_id, std::vector<OptionIssue> issues);
  const std::vector<OptionIssue>& issues() const { return issues_; }

 private:
  std::vector<OptionIssue> issues_;
};

/// Throws std::invalid_argument naming the env, the action and the valid range.
void check_action(const std::string& env_id, int64_t action, int64_t num_actions);

}  // namespace mdqn::envs
