#pragma once
// Median time of a callable for the hidden timing cases: wall microseconds, or process CPU time
// with MDQN_TIMING_CPU=1 (steadier on a shared machine). Five untimed calls come first.
#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <functional>
#include <vector>

namespace mdqn::testing {

inline double median_us(const std::function<void()>& fn, int reps) {
  const char* env = std::getenv("MDQN_TIMING_CPU");
  const bool cpu = env && env[0] == '1';
  for (int i = 0; i < 5; ++i) fn();
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::clock_t c0 = std::clock();
    fn();
    t.push_back(cpu ? 1e6 * static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC
                    : std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  std::nth_element(t.begin(), t.begin() + reps / 2, t.end());
  return t[reps / 2];
}

}  // namespace mdqn::testing
