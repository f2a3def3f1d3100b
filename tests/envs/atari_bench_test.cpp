// Throughput of the Atari env (hidden: run `mdqn_envs_tests "[.atari-bench]"`), to compare with
// ale-py's own Python loop (tests/envs/atari_bench_ale_py.py) on the same machine. Prints steps per
// CPU second.
#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <string>

#include "envs/atari/atari_env.h"

using mdqn::envs::AtariEnv;
using mdqn::envs::parse_atari_options;

namespace {
// Process CPU time, not wall time: the shared 2-core machine is often oversubscribed, and CPU time
// is what the env costs the trainer.
struct CpuClock {
  static std::chrono::duration<double> now() { return std::chrono::duration<double>(std::clock() / double(CLOCKS_PER_SEC)); }
};
double seconds_since(std::chrono::duration<double> t0) { return (CpuClock::now() - t0).count(); }

// Median of 5 repeats of `steps` agent steps with a fixed action cycle. Resets (a ROM reload each,
// as Gymnasium's reset(seed)) are timed apart: reset_seconds gets their mean.
template <typename StepFn>
double steps_per_second(AtariEnv& env, int steps, StepFn step, double* reset_seconds = nullptr) {
  std::vector<double> rates;
  double reset_total = 0;
  int resets = 0;
  for (int rep = 0; rep < 5; ++rep) {
    auto r0 = CpuClock::now();
    env.reset_frame(static_cast<uint64_t>(rep));
    reset_total += seconds_since(r0);
    ++resets;
    double stepping = 0;
    auto t0 = CpuClock::now();
    for (int t = 0; t < steps; ++t) {
      if (!step(t)) continue;
      stepping += seconds_since(t0);
      r0 = CpuClock::now();
      env.reset_frame(static_cast<uint64_t>(rep));
      reset_total += seconds_since(r0);
      ++resets;
      t0 = CpuClock::now();
    }
    stepping += seconds_since(t0);
    rates.push_back(steps / stepping);
  }
  if (reset_seconds) *reset_seconds = reset_total / resets;
  std::sort(rates.begin(), rates.end());
  return rates[2];
}
}  // namespace

TEST_CASE("Atari env throughput", "[.atari-bench]") {
  const int steps = 2000;
  AtariEnv raw(parse_atari_options("ALE/Pong-v5", {{"grayscale_obs", "false"}, {"screen_size", "0"}}));
  double reset_s = 0;
  const double raw_sps = steps_per_second(
      raw, steps,
      [&](int t) {
        const auto s = raw.step_frame(t % 6);
        return s.terminated || s.truncated;
      },
      &reset_s);
  std::printf("ALE/Pong-v5 raw RGB, typed path      : %8.0f steps/s (%s)\n", raw_sps, raw.backend_description().c_str());
  std::printf("reset(seed) = seeded ROM reload      : %8.1f ms\n", 1e3 * reset_s);
  if (!mdqn::envs::atari::preprocessing_available()) return;
  AtariEnv env(parse_atari_options("ALE/Pong-v5", {}));
  const double typed_sps = steps_per_second(env, steps, [&](int t) {
    const auto s = env.step_frame(t % 6);
    return s.terminated || s.truncated;
  });
  std::printf("ALE/Pong-v5 84x84 gray, typed path   : %8.0f steps/s\n", typed_sps);
  const double float_sps = steps_per_second(env, steps, [&](int t) {
    const auto s = env.step(t % 6);
    return s.terminated || s.truncated;
  });
  std::printf("ALE/Pong-v5 84x84 gray, float Env API: %8.0f steps/s\n", float_sps);

  mdqn::envs::atari::FramePreprocessor pre(mdqn::envs::atari::PreprocessConfig{}, 210, 160);
  const auto rgb = env.render_rgb();
  std::vector<uint8_t> out(84 * 84);
  const int n = 20000;
  const auto t0 = CpuClock::now();
  for (int i = 0; i < n; ++i) pre.apply(rgb.data(), out.data());
  std::printf("preprocessing alone (gray + resize)  : %8.2f us/frame\n", 1e6 * seconds_since(t0) / n);
  CHECK(raw_sps > 0);
}
