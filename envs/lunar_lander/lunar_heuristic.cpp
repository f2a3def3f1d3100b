// Upstream's LunarLander heuristic (gymnasium/envs/box2d/lunar_lander.py v1.4.0, `heuristic`).
#include "envs/lunar_lander/lunar_heuristic.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mdqn::envs::lunar {

int64_t heuristic_action(const std::vector<float>& obs) {
  if (obs.size() != 8)
    throw std::invalid_argument("lunar heuristic: observation must hold 8 values, got " + std::to_string(obs.size()));
  const double s0 = obs[0], s1 = obs[1], s3 = obs[3], s4 = obs[4], s5 = obs[5];
  // Tilt toward the pad: right of centre or moving right wants a positive (CCW) angle.
  const double angle_targ = std::clamp(s0 * 0.5 + obs[2] * 1.0, -0.4, 0.4);
  const double hover_targ = 0.55 * std::abs(s0);
  double angle_todo = (angle_targ - s4) * 0.5 - s5 * 1.0;
  double hover_todo = (hover_targ - s1) * 0.5 - s3 * 0.5;
  if (obs[6] != 0.0f || obs[7] != 0.0f) {
    // After touchdown only brake the fall.
    angle_todo = 0;
    hover_todo = -s3 * 0.5;
  }
  if (hover_todo > std::abs(angle_todo) && hover_todo > 0.05) return 2;
  if (angle_todo < -0.05) return 3;
  if (angle_todo > +0.05) return 1;
  return 0;
}

}  // namespace mdqn::envs::lunar
