#pragma once
// Linear schedules in env steps (epsilon, PER beta), SB3 semantics: progress counts from step 0.
#include <algorithm>
#include <cstdint>

namespace mdqn::core {

struct LinearSchedule {
  double start = 1.0;
  double end = 0.0;
  int64_t steps = 1;  ///< steps from start to end; the value stays at `end` afterwards
  double at(int64_t step) const {
    const double frac = std::min(1.0, static_cast<double>(std::max<int64_t>(step, 0)) / static_cast<double>(std::max<int64_t>(steps, 1)));
    return start + (end - start) * frac;
  }
};

}  // namespace mdqn::core
