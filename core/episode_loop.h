#pragma once
// The one episode loop of every tool that plays episodes (greedy evaluation in training, `mdqn eval`,
// `mdqn rollout`): reset the env with a seed, keep the window of the last T observations, step with
// the chosen action, tally return and length, stop at terminated or truncated.
//
// EpisodeLoop is stepped by its caller, so a population can step its members' loops in lockstep
// behind one batched forward (core/evaluation.cpp); run_episode() drives one loop to the end with
// an action chooser.
#include <cstdint>
#include <functional>
#include <vector>

#include "core/sequence_window.h"
#include "envs/env.h"

namespace mdqn::core {

/// One episode of a loop: its number on that loop (0, 1, ...), its reset seed and its tally.
struct EpisodeRecord {
  int64_t episode = 0;
  uint64_t seed = 0;
  double episode_return = 0.0;
  int64_t length = 0;  ///< agent steps
  bool terminated = false;
  bool truncated = false;
};

/// Optional hooks for recording (video frames, traces); each may be empty. They run after the env
/// has reset or stepped, so the env shows the state the observation describes.
struct EpisodeObserver {
  std::function<void(const envs::Env& env)> after_reset;
  std::function<void(const envs::Env& env, const envs::StepResult& step)> after_step;
};

/// The action for the window: T * obs floats, oldest observation first.
using ActionChooser = std::function<int64_t(const std::vector<float>& window)>;

class EpisodeLoop {
 public:
  /// Plays episodes of `env`, which must outlive the loop, with a window of `sequence_length`
  /// observations (`zero_pad`: see SequenceWindow). With sequence_length 1 the window is the
  /// env's last observation.
  EpisodeLoop(envs::Env& env, int64_t sequence_length, bool zero_pad = false, EpisodeObserver observer = {});

  /// Starts the next episode: resets the env with `seed` and the window with its first observation.
  void begin(uint64_t seed);
  /// Advances the running episode by `action` and returns that step (valid until the next call).
  /// The window takes the new observation unless the episode ended. std::logic_error when no
  /// episode is running (before begin() or after the end).
  const envs::StepResult& step(int64_t action);

  /// The actor's input for the next step; its address stays the same for the loop's lifetime.
  const std::vector<float>& window() const { return window_.data(); }
  /// Whether an episode was begun and has not ended yet.
  bool running() const { return running_; }
  /// The current (or last) episode so far.
  const EpisodeRecord& record() const { return record_; }

 private:
  envs::Env& env_;
  SequenceWindow window_;
  EpisodeObserver observer_;
  EpisodeRecord record_;
  envs::StepResult last_;
  int64_t begun_ = 0;
  bool running_ = false;
};

/// Plays one whole episode on `loop` from `seed`, acting by `choose(window)` at every step.
EpisodeRecord run_episode(EpisodeLoop& loop, uint64_t seed, const ActionChooser& choose);

}  // namespace mdqn::core
