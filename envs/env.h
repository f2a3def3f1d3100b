#pragma once
// The environment contract: Gymnasium semantics, upstream ids, float32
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

/// A picture of an env's current state: row-major (height, width, 3), one byte per channel.
struct RgbImage {
  int width = 0;
  int height = 0;
  std::vector<uint8_t> pixels;  ///< height * width * 3 bytes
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

  // Optional capabilities. An env provides one by overriding both functions of its pair; the
  // defaults say "not supported". Tools (videos, scripted rollouts) use only these, never the
  // concrete env type, so a new env needs no edit outside its own folder and the registry.

  /// Whether render_rgb_image() works for this env in this build (some renderers need OpenCV).
  virtual bool has_rgb_render() const { return false; }
  /// The current state as an RGB image; call after reset(). Default: throws std::logic_error
  /// naming the env.
  virtual RgbImage render_rgb_image() const;
  /// Whether the env provides a scripted controller (heuristic_action()).
  virtual bool has_heuristic() const { return false; }
  /// The env's scripted controller: the action for the current state, where `observation` is the
  /// observation the env returned last (a controller may also read state the observation hides).
  /// Default: throws std::logic_error naming the env.
  virtual int64_t heuristic_action(const std::vector<float>& observation) const;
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
