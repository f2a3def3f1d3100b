#include "core/episode_loop.h"

#include <stdexcept>
#include <string>
#include <utility>

namespace mdqn::core {

namespace {
int64_t numel_of(const std::vector<int64_t>& shape) {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}
}  // namespace

EpisodeLoop::EpisodeLoop(envs::Env& env, int64_t sequence_length, bool zero_pad, EpisodeObserver observer)
    : env_(env),
      window_(numel_of(env.observation_shape()), sequence_length, zero_pad),
      observer_(std::move(observer)) {}

void EpisodeLoop::begin(uint64_t seed) {
  record_ = EpisodeRecord{};
  record_.episode = begun_++;
  record_.seed = seed;
  window_.reset(env_.reset(seed));
  running_ = true;
  if (observer_.after_reset) observer_.after_reset(env_);
}

const envs::StepResult& EpisodeLoop::step(int64_t action) {
  if (!running_)
    throw std::logic_error("EpisodeLoop::step: no episode of " + env_.id() + " is running (call begin() first)");
  last_ = env_.step(action);
  record_.episode_return += last_.reward;
  ++record_.length;
  if (observer_.after_step) observer_.after_step(env_, last_);
  if (last_.terminated || last_.truncated) {
    record_.terminated = last_.terminated;
    record_.truncated = last_.truncated;
    running_ = false;
  } else {
    window_.push(last_.observation);
  }
  return last_;
}

EpisodeRecord run_episode(EpisodeLoop& loop, uint64_t seed, const ActionChooser& choose) {
  loop.begin(seed);
  while (loop.running()) loop.step(choose(loop.window()));
  return loop.record();
}

}  // namespace mdqn::core
