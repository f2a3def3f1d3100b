// Vehicle behaviour on the highway road: see highway_road.h. Every formula keeps upstream's
// evaluation order (highway-env 1.12.1 kinematics.py, controller.py, behavior.py, road.py, lane.py);
// the shortcuts taken for straight driving (heading 0, zero steering) give the same doubles.
#include "envs/highway/highway_road.h"

#include <algorithm>
#include <cmath>

namespace mdqn::envs::highway {

namespace {
constexpr double kPi = 3.141592653589793;
constexpr double kKpA = 1.0 / 0.6;          // ControlledVehicle.KP_A = 1 / TAU_ACC
constexpr double kKpHeading = 1.0 / 0.2;    // 1 / TAU_HEADING
constexpr double kKpLateral = 1.0 / 0.6;    // 1 / TAU_LATERAL
constexpr double kMaxSteering = kPi / 3.0;
constexpr double kTargetSpeeds[3] = {20.0, 25.0, 30.0};  // MDPVehicle.DEFAULT_TARGET_SPEEDS

double clip(double x, double lo, double hi) { return std::min(std::max(x, lo), hi); }

double not_zero(double x) {
  const double eps = 1e-2;
  if (std::abs(x) > eps) return x;
  return x >= 0 ? eps : -eps;
}

int speed_to_index(double speed) {
  const double x = (speed - kTargetSpeeds[0]) / (kTargetSpeeds[2] - kTargetSpeeds[0]);
  // np.round rounds half to even: nearbyint in the default rounding mode does the same.
  return static_cast<int>(clip(std::nearbyint(x * 2.0), 0.0, 2.0));
}

double lane_y(int lane) { return static_cast<double>(lane * 4); }  // lane * DEFAULT_WIDTH, exact

bool reachable(int lane, double x, double y) {
  return std::abs(y - lane_y(lane)) <= 2.0 * k::kLaneWidth && 0.0 <= x && x < k::kLaneLength + k::kLaneVehicleLength;
}
}  // namespace

double floored_mod(double a, double b) {
  double m = std::fmod(a, b);
  if (m != 0.0) {
    if ((b < 0) != (m < 0)) m += b;
  } else {
    m = std::copysign(0.0, b);
  }
  return m;
}

double wrap_to_pi(double x) { return floored_mod(x + kPi, 2.0 * kPi) - kPi; }

int Road::closest_lane(double x, double y, double heading) const {
  // distance_with_heading: |r| + max(s - length, 0) + max(0 - s, 0) + |wrap_to_pi(heading - 0)|.
  const double angle = heading == 0.0 ? 0.0 : std::abs(wrap_to_pi(heading));
  const double past_end = x - k::kLaneLength >= 0.0 ? x - k::kLaneLength : 0.0;
  const double before_start = 0.0 - x >= 0.0 ? 0.0 - x : 0.0;
  int best = 0;
  double best_d = 0.0;
  for (int i = 0; i < lanes_; ++i) {
    const double d = std::abs(y - lane_y(i)) + past_end + before_start + angle;
    if (i == 0 || d < best_d) {
      best = i;
      best_d = d;
    }
  }
  return best;
}

bool Road::on_lane(int lane, double x, double y, double margin) const {
  return std::abs(y - lane_y(lane)) <= k::kLaneWidth / 2.0 + margin && -k::kLaneVehicleLength <= x &&
         x < k::kLaneLength + k::kLaneVehicleLength;
}

void Road::update_state(Vehicle& v) {
  v.lane = closest_lane(v.x, v.y, v.heading);
  if (v.heading == 0.0) {
    v.cos_h = 1.0;
    v.sin_h = 0.0;
  } else {
    v.cos_h = std::cos(v.heading);
    v.sin_h = std::sin(v.heading);
  }
  v.vx = v.speed * v.cos_h;
  v.vy = v.speed * v.sin_h;
}

Vehicle& Road::spawn(bool is_ego, double x, double y, double speed) {
  Vehicle v;
  v.is_ego = is_ego;
  v.x = x;
  v.y = y;
  v.speed = speed;
  update_state(v);
  v.target_lane = v.lane;
  if (is_ego) {
    v.speed_index = speed_to_index(speed);
    v.target_speed = kTargetSpeeds[v.speed_index];
  } else {
    v.target_speed = speed;
    v.timer = floored_mod((x + y) * kPi, k::kLaneChangeDelay);
  }
  vehicles_.push_back(v);
  return vehicles_.back();
}

void Road::apply_meta_action(MetaAction a) {
  Vehicle& e = vehicles_[0];
  switch (a) {
    case MetaAction::kLaneLeft:
    case MetaAction::kLaneRight: {
      // Lane changes start from the current target lane, not the current lane (as upstream's).
      const int step = a == MetaAction::kLaneRight ? 1 : -1;
      const int t = std::min(std::max(e.target_lane + step, 0), lanes_ - 1);
      if (reachable(t, e.x, e.y)) e.target_lane = t;
      break;
    }
    case MetaAction::kFaster:
    case MetaAction::kSlower: {
      // FASTER / SLOWER index from the actual speed (quirk Q9).
      const int idx = speed_to_index(e.speed) + (a == MetaAction::kFaster ? 1 : -1);
      e.speed_index = std::min(std::max(idx, 0), 2);
      e.target_speed = kTargetSpeeds[e.speed_index];
      break;
    }
    case MetaAction::kIdle:
      break;
  }
}

double Road::steering_control(const Vehicle& v, int target_lane) const {
  const double r = v.y - lane_y(target_lane);
  if (r == 0.0 && v.heading == 0.0) return 0.0;  // every stage below maps 0 to 0
  const double lateral_speed = -kKpLateral * r;
  const double heading_command = std::asin(clip(lateral_speed / not_zero(v.speed), -1.0, 1.0));
  const double heading_ref = 0.0 + clip(heading_command, -kPi / 4.0, kPi / 4.0);
  const double heading_rate = kKpHeading * wrap_to_pi(heading_ref - v.heading);
  const double slip = std::asin(clip(k::kLength / 2.0 / not_zero(v.speed) * heading_rate, -1.0, 1.0));
  return clip(std::atan(2.0 * std::tan(slip)), -kMaxSteering, kMaxSteering);
}

void Road::index_lanes() {
  lane_index_.resize(static_cast<size_t>(lanes_));
  for (int l = 0; l < lanes_; ++l) {
    auto& entries = lane_index_[static_cast<size_t>(l)];
    entries.clear();
    const double y0 = lane_y(l);
    const int n = static_cast<int>(vehicles_.size());
    for (int j = 0; j < n; ++j) {
      const Vehicle& u = vehicles_[static_cast<size_t>(j)];
      // on_lane with margin 1: a vehicle mid lane change can count in two lanes (quirk Q13).
      if (std::abs(u.y - y0) <= k::kLaneWidth / 2.0 + 1.0 && -k::kLaneVehicleLength <= u.x &&
          u.x < k::kLaneLength + k::kLaneVehicleLength)
        entries.push_back({u.x, j});
    }
    // Insertion sort: the lists are nearly sorted already, since traffic keeps its order.
    for (size_t a = 1; a < entries.size(); ++a) {
      const LaneEntry e = entries[a];
      size_t b = a;
      while (b > 0 && (entries[b - 1].x > e.x || (entries[b - 1].x == e.x && entries[b - 1].index > e.index))) {
        entries[b] = entries[b - 1];
        --b;
      }
      entries[b] = e;
    }
  }
}

Road::Neighbours Road::neighbours(int vi, int lane) const {
  // Upstream scans the road list: front = smallest s_U >= s (ties: the later vehicle in list
  // order), rear = largest s_U < s (ties: the earlier one). The sorted lane list gives the same.
  const double s = vehicles_[static_cast<size_t>(vi)].x;
  const auto& entries = lane_index_[static_cast<size_t>(lane)];
  Neighbours nb;
  const size_t n = entries.size();
  size_t p = 0;
  while (p < n && entries[p].x < s) ++p;
  if (p > 0) {
    size_t q = p - 1;
    while (q > 0 && entries[q - 1].x == entries[q].x) --q;
    nb.rear = entries[q].index;
  }
  size_t f = p;
  while (f < n && entries[f].index == vi) ++f;
  if (f < n) {
    const double xf = entries[f].x;
    size_t last = f;
    for (size_t m = f + 1; m < n && entries[m].x == xf; ++m)
      if (entries[m].index != vi) last = m;
    nb.front = entries[last].index;
  }
  return nb;
}

double Road::desired_gap(int ego, int front) const {
  const Vehicle& e = vehicles_[static_cast<size_t>(ego)];
  const Vehicle& f = vehicles_[static_cast<size_t>(front)];
  const double ab = -k::kComfortAccMax * k::kComfortAccMin;
  const double dv = (e.vx - f.vx) * e.cos_h + (e.vy - f.vy) * e.sin_h;  // beta-free velocities (Q14)
  return k::kDistanceWanted + e.speed * k::kTimeWanted + e.speed * dv / (2.0 * std::sqrt(ab));
}

double Road::idm_free_term(int caller, int ego) const {
  const Vehicle& e = vehicles_[static_cast<size_t>(ego)];
  const double v0 = clip(e.target_speed, 0.0, k::kSpeedLimit);
  const double ratio = std::max(e.speed, 0.0) / std::abs(not_zero(v0));
  return k::kComfortAccMax * (1.0 - std::pow(ratio, vehicles_[static_cast<size_t>(caller)].delta));
}

double Road::idm(int caller, int ego, int front, const double* free_term) const {
  if (ego < 0) return 0.0;
  double acc = free_term ? *free_term : idm_free_term(caller, ego);
  if (front >= 0) {
    // Centre-to-centre distance; the desired gap is not clamped at 0 (quirk Q12).
    const double d = vehicles_[static_cast<size_t>(front)].x - vehicles_[static_cast<size_t>(ego)].x;
    const double q = desired_gap(ego, front) / not_zero(d);
    acc -= k::kComfortAccMax * (q * q);
  }
  return acc;
}

bool Road::mobil(int i, int lane) const {
  const Neighbours nn = neighbours(i, lane);
  const double new_following_pred_a = idm(i, nn.rear, i);
  if (new_following_pred_a < -k::kLaneChangeMaxBrakingImposed) return false;
  const Neighbours on = neighbours(i, vehicles_[static_cast<size_t>(i)].lane);
  const double free_term = idm_free_term(i, i);
  const double self_pred_a = idm(i, i, nn.front, &free_term);
  const double self_a = idm(i, i, on.front, &free_term);
  // POLITENESS is 0, so the followers' terms add exactly 0 and are not evaluated.
  return !(self_pred_a - self_a < k::kLaneChangeMinAccGain);
}

void Road::change_lane_policy(int i) {
  Vehicle& self = vehicles_[static_cast<size_t>(i)];
  if (self.lane != self.target_lane) {
    // Abort if another vehicle is already moving into our target lane just ahead (order-dependent, Q15).
    const int n = static_cast<int>(vehicles_.size());
    for (int j = 0; j < n; ++j) {
      if (j == i) continue;
      const Vehicle& v = vehicles_[static_cast<size_t>(j)];
      if (v.lane != self.target_lane && v.target_lane == self.target_lane) {
        const double d = v.x - self.x;
        const double d_star = desired_gap(i, j);
        if (0.0 < d && d < d_star) {
          self.target_lane = self.lane;
          break;
        }
      }
    }
    return;
  }
  // Strictly greater: 0.2 added five times is exactly 1.0, so decisions come every 6 frames (Q5).
  if (!(k::kLaneChangeDelay < self.timer)) return;
  self.timer = 0.0;
  const int sides[2] = {self.lane - 1, self.lane + 1};
  for (int lane : sides) {
    if (lane < 0 || lane >= lanes_) continue;
    if (!reachable(lane, self.x, self.y)) continue;
    if (std::abs(self.speed) < 1.0) continue;
    if (mobil(i, lane)) self.target_lane = lane;
  }
}

void Road::act_traffic(int i) {
  if (vehicles_[static_cast<size_t>(i)].crashed) return;  // keeps its last command; step() brakes
  change_lane_policy(i);
  Vehicle& v = vehicles_[static_cast<size_t>(i)];
  const double steering = clip(steering_control(v, v.target_lane), -kMaxSteering, kMaxSteering);
  // The free-road term depends on this vehicle only: computed once for both lanes (pow is costly).
  const double free_term = idm_free_term(i, i);
  double acc = idm(i, i, neighbours(i, v.lane).front, &free_term);
  if (v.lane != v.target_lane) acc = std::min(acc, idm(i, i, neighbours(i, v.target_lane).front, &free_term));
  v.steering = steering;
  v.acceleration = clip(acc, -k::kAccMax, k::kAccMax);
}

void Road::act() {
  index_lanes();
  Vehicle& e = vehicles_[0];
  e.steering = clip(steering_control(e, e.target_lane), -kMaxSteering, kMaxSteering);
  e.acceleration = kKpA * (e.target_speed - e.speed);  // the ego command is not clipped to +-6
  const int n = static_cast<int>(vehicles_.size());
  for (int i = 1; i < n; ++i) act_traffic(i);
}

void Road::integrate(Vehicle& v, double dt) {
  if (!v.is_ego) v.timer += dt;
  if (v.crashed) {
    v.steering = 0.0;
    v.acceleration = -1.0 * v.speed;
  }
  if (v.speed > k::kMaxSpeed) v.acceleration = std::min(v.acceleration, 1.0 * (k::kMaxSpeed - v.speed));
  else if (v.speed < -k::kMaxSpeed) v.acceleration = std::max(v.acceleration, 1.0 * (-k::kMaxSpeed - v.speed));
  const double beta = v.steering == 0.0 ? 0.0 : std::atan(1.0 / 2.0 * std::tan(v.steering));
  const double angle = v.heading + beta;
  const double c = angle == 0.0 ? 1.0 : std::cos(angle);
  const double s = angle == 0.0 ? 0.0 : std::sin(angle);
  v.x += v.speed * c * dt;
  v.y += v.speed * s * dt;
  if (v.has_impact) {
    v.x += v.impact_x;
    v.y += v.impact_y;
    v.crashed = true;
    v.has_impact = false;
  }
  if (beta != 0.0) v.heading += v.speed * std::sin(beta) / (k::kLength / 2.0) * dt;
  v.speed += v.acceleration * dt;
  update_state(v);
}

void Road::step(double dt) {
  for (Vehicle& v : vehicles_) integrate(v, dt);
  // Pairs (i < j) in upstream's order, skipping those where neither vehicle checks collisions.
  checking_.clear();
  const size_t n = vehicles_.size();
  for (size_t i = 0; i < n; ++i)
    if (vehicles_[i].check_collisions) checking_.push_back(static_cast<int>(i));
  for (size_t i = 0; i < n; ++i) {
    if (vehicles_[i].check_collisions) {
      for (size_t j = i + 1; j < n; ++j) handle_collision(vehicles_[i], vehicles_[j], dt);
    } else {
      for (int j : checking_)
        if (static_cast<size_t>(j) > i) handle_collision(vehicles_[i], vehicles_[static_cast<size_t>(j)], dt);
    }
  }
}

}  // namespace mdqn::envs::highway
