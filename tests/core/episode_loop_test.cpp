#include "core/episode_loop.h"

#include <catch2/catch.hpp>

#include <stdexcept>
#include <string>
#include <vector>

#include "core/sequence_window.h"
#include "envs/cartpole/cartpole.h"

using mdqn::core::EpisodeLoop;
using mdqn::core::EpisodeObserver;
using mdqn::core::EpisodeRecord;
using mdqn::core::run_episode;
namespace envs = mdqn::envs;

namespace {

// Observation {t, seed}; reward 0.1 * t + 0.25 * action (fractional, so sums round); terminates
// when the action is `terminal_action`, truncates on step `max_steps`.
class CountingEnv : public envs::Env {
 public:
  CountingEnv(int64_t max_steps, int64_t terminal_action) : max_steps_(max_steps), terminal_action_(terminal_action) {}
  std::string id() const override { return "Counting-v0"; }
  std::vector<int64_t> observation_shape() const override { return {2}; }
  int64_t num_actions() const override { return 4; }
  std::vector<float> reset(uint64_t seed) override {
    seed_ = seed;
    t_ = 0;
    ++resets;
    return obs();
  }
  envs::StepResult step(int64_t action) override {
    envs::check_action(id(), action, num_actions());
    ++t_;
    envs::StepResult r;
    r.observation = obs();
    r.reward = 0.1 * static_cast<double>(t_) + 0.25 * static_cast<double>(action);
    r.terminated = action == terminal_action_;
    r.truncated = t_ >= max_steps_;
    return r;
  }
  int64_t t() const { return t_; }
  int64_t resets = 0;

 private:
  std::vector<float> obs() const { return {static_cast<float>(t_), static_cast<float>(seed_)}; }
  int64_t max_steps_, terminal_action_;
  int64_t t_ = 0;
  uint64_t seed_ = 0;
};

// The loop every tool ran before core/episode_loop.h, written out.
EpisodeRecord hand_written(envs::Env& env, int64_t T, uint64_t seed, int64_t (*choose)(const std::vector<float>&)) {
  mdqn::core::SequenceWindow window(4, T);
  EpisodeRecord e;
  e.seed = seed;
  window.reset(env.reset(seed));
  for (;;) {
    const envs::StepResult s = env.step(choose(window.data()));
    e.episode_return += s.reward;
    ++e.length;
    if (s.terminated || s.truncated) {
      e.terminated = s.terminated;
      e.truncated = s.truncated;
      return e;
    }
    window.push(s.observation);
  }
}

// Pushes toward the pole's lean, damped by where it leaned two steps ago (reads the whole window).
int64_t lean_policy(const std::vector<float>& w) { return w[10] + 0.5f * w[11] - 0.8f * w[2] > 0 ? 1 : 0; }

}  // namespace

TEST_CASE("EpisodeLoop: CartPole episodes match a hand-written loop", "[core][episode_loop]") {
  for (const int64_t max_steps : {500, 25}) {
    CAPTURE(max_steps);
    envs::CartPoleOptions opt;
    opt.max_episode_steps = max_steps;
    envs::CartPole a(opt), b(opt);
    EpisodeLoop loop(a, 3);
    for (uint64_t seed : {3u, 4u, 5u}) {
      const EpisodeRecord got = run_episode(loop, seed, lean_policy);
      const EpisodeRecord want = hand_written(b, 3, seed, lean_policy);
      CHECK(got.episode == static_cast<int64_t>(seed - 3));
      CHECK(got.seed == seed);
      CHECK(got.episode_return == want.episode_return);
      CHECK(got.length == want.length);
      CHECK(got.terminated == want.terminated);
      CHECK(got.truncated == want.truncated);
      CHECK(a.state() == b.state());
      if (max_steps == 25) CHECK(got.length <= 25);
    }
  }
}

TEST_CASE("EpisodeLoop: truncation and termination end the episode", "[core][episode_loop]") {
  CountingEnv env(4, /*terminal_action=*/3);
  EpisodeLoop loop(env, 2);
  const EpisodeRecord r = run_episode(loop, 9, [](const std::vector<float>&) { return int64_t{1}; });
  CHECK(r.length == 4);
  CHECK(r.truncated);
  CHECK_FALSE(r.terminated);
  double want = 0;
  for (int t = 1; t <= 4; ++t) want += 0.1 * t + 0.25 * 1;
  CHECK(r.episode_return == want);
  CHECK_FALSE(loop.running());
  CHECK(env.t() == 4);
  CHECK_THROWS_AS(loop.step(1), std::logic_error);
  CHECK(env.t() == 4);  // the env was not stepped past its end

  // Termination on the second step, before the time limit.
  int64_t calls = 0;
  const EpisodeRecord d = run_episode(loop, 10, [&](const std::vector<float>&) { return ++calls == 2 ? 3 : 0; });
  CHECK(d.episode == 1);
  CHECK(d.length == 2);
  CHECK(d.terminated);
  CHECK_FALSE(d.truncated);
  CHECK(env.resets == 2);
}

TEST_CASE("EpisodeLoop: the observer sees the reset and every step, the chooser the window", "[core][episode_loop]") {
  CountingEnv env(50, /*terminal_action=*/2);
  std::vector<std::string> events;
  double observed_return = 0;
  EpisodeObserver observer;
  observer.after_reset = [&](const envs::Env& e) { events.push_back("reset " + e.id()); };
  observer.after_step = [&](const envs::Env& e, const envs::StepResult& s) {
    CHECK(&e == &env);
    observed_return += s.reward;
    events.push_back("step " + std::to_string(static_cast<int>(s.observation[0])));
  };
  EpisodeLoop loop(env, 2, /*zero_pad=*/true, observer);
  std::vector<std::vector<float>> seen;
  const EpisodeRecord r = run_episode(loop, 7, [&](const std::vector<float>& w) {
    seen.push_back(w);
    return seen.size() == 3 ? 2 : 1;
  });
  CHECK(events == std::vector<std::string>{"reset Counting-v0", "step 1", "step 2", "step 3"});
  CHECK(observed_return == r.episode_return);
  CHECK(r.length == 3);
  REQUIRE(seen.size() == 3);
  CHECK(seen[0] == std::vector<float>{0, 0, 0, 7});  // zero padding before the first observation
  CHECK(seen[1] == std::vector<float>{0, 7, 1, 7});
  CHECK(seen[2] == std::vector<float>{1, 7, 2, 7});
  CHECK(loop.window() == seen[2]);  // the final observation does not enter the window
}

TEST_CASE("EpisodeLoop: step before begin is an error", "[core][episode_loop]") {
  CountingEnv env(5, 3);
  EpisodeLoop loop(env, 1);
  CHECK_FALSE(loop.running());
  CHECK_THROWS_WITH(loop.step(0), Catch::Contains("no episode of Counting-v0 is running"));
  loop.begin(1);
  CHECK(loop.running());
  CHECK(loop.window() == std::vector<float>{0, 1});
  CHECK(loop.step(0).observation == std::vector<float>{1, 1});
  CHECK(loop.window() == std::vector<float>{1, 1});
}
