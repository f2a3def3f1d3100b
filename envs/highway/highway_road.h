#pragma once
// The straight multi-lane road of highway-fast-v0 and the vehicles on it: kinematic bicycle model,
// MDPVehicle (ego) and IDMVehicle (IDM + MOBIL) controllers, neighbour search and ego collisions.
// Port of highway-env 1.12.1 (github.com/Farama-Foundation/HighwayEnv). Arithmetic follows upstream's
// order of operations so that results match bit for bit.
#include <cstdint>
#include <vector>

namespace mdqn::envs::highway {

/// Constants of upstream's vehicle classes (Vehicle, ControlledVehicle, MDPVehicle, IDMVehicle).
namespace k {
constexpr double kLength = 5.0;             ///< [m] vehicle length
constexpr double kWidth = 2.0;              ///< [m] vehicle width
constexpr double kMaxSpeed = 40.0;          ///< [m/s]
constexpr double kLaneWidth = 4.0;          ///< [m]
constexpr double kLaneLength = 10000.0;     ///< [m]
constexpr double kSpeedLimit = 30.0;        ///< [m/s] on every lane
constexpr double kLaneVehicleLength = 5.0;  ///< [m] margin of AbstractLane.on_lane
constexpr double kAccMax = 6.0;             ///< [m/s^2] IDM command clip
constexpr double kComfortAccMax = 3.0;      ///< [m/s^2] IDM a
constexpr double kComfortAccMin = -5.0;     ///< [m/s^2] IDM b
constexpr double kDistanceWanted = 5.0 + kLength;  ///< [m] IDM s0, centre to centre
constexpr double kTimeWanted = 1.5;         ///< [s] IDM T
constexpr double kLaneChangeMinAccGain = 0.2;
constexpr double kLaneChangeMaxBrakingImposed = 2.0;
constexpr double kLaneChangeDelay = 1.0;    ///< [s]
}  // namespace k

/// One vehicle (appendix B of the spec). Index 0 of the road is the ego (an MDPVehicle).
struct Vehicle {
  bool is_ego = false;
  double x = 0, y = 0;      ///< [m] world position
  double heading = 0;       ///< [rad], never wrapped
  double speed = 0;         ///< [m/s]
  double steering = 0;      ///< last command [rad]
  double acceleration = 0;  ///< last command [m/s^2]
  int lane = 0;             ///< closest lane id
  int target_lane = 0;
  double target_speed = 0;  ///< [m/s]
  int speed_index = 0;      ///< ego only: index into the target speeds {20, 25, 30}
  double delta = 4.0;       ///< IDM velocity exponent (traffic redraws it at spawn)
  double timer = 0;         ///< [s] lane-change decision clock (traffic)
  bool crashed = false;
  bool check_collisions = true;
  bool has_impact = false;  ///< an impact pending for the next integration
  double impact_x = 0, impact_y = 0;
  // Cached on every state update: direction (cos, sin) of the heading and the beta-free velocity.
  double cos_h = 1, sin_h = 0, vx = 0, vy = 0;
};

/// Meta-actions of DiscreteMetaAction, in upstream's index order.
enum class MetaAction : int { kLaneLeft = 0, kIdle = 1, kLaneRight = 2, kFaster = 3, kSlower = 4 };

class Road {
 public:
  explicit Road(int lanes_count) : lanes_(lanes_count) {}

  int lanes_count() const { return lanes_; }
  std::vector<Vehicle>& vehicles() { return vehicles_; }
  const std::vector<Vehicle>& vehicles() const { return vehicles_; }

  /// Appends a vehicle at (x, y) with heading 0: closest lane, target lane, direction caches.
  /// Traffic gets target speed = speed and the position-derived timer; the ego target speed 25.
  Vehicle& spawn(bool is_ego, double x, double y, double speed);

  /// Applies a meta-action's target changes to the ego (the command itself is computed by act()).
  void apply_meta_action(MetaAction a);
  /// "Road act": recomputes every vehicle's command, in list order.
  void act();
  /// "Road step": integrates every vehicle by dt, then runs the ego collision checks.
  void step(double dt);

  /// Closest lane by upstream's distance_with_heading arg-min (first minimum wins).
  int closest_lane(double x, double y, double heading) const;
  /// Whether (x, y) lies on lane `lane` with lateral `margin` (AbstractLane.on_lane).
  bool on_lane(int lane, double x, double y, double margin) const;

 private:
  struct Neighbours {
    int front = -1;
    int rear = -1;
  };
  /// A vehicle counted on a lane for the neighbour search (on_lane with margin 1).
  struct LaneEntry {
    double x;
    int index;
  };
  /// Rebuilds the per-lane lists, sorted by (x, index); positions do not change during act().
  void index_lanes();
  Neighbours neighbours(int v, int lane) const;
  /// IDM acceleration of `ego` behind `front` with `caller`'s parameters; `free_term`, when given,
  /// is the already computed a * (1 - (v / v0)^delta) of this (caller, ego) pair.
  double idm(int caller, int ego, int front, const double* free_term = nullptr) const;
  double idm_free_term(int caller, int ego) const;
  double desired_gap(int ego, int front) const;
  double steering_control(const Vehicle& v, int target_lane) const;
  void act_traffic(int i);
  void change_lane_policy(int i);
  bool mobil(int i, int lane) const;
  void integrate(Vehicle& v, double dt);
  void update_state(Vehicle& v);
  void handle_collision(Vehicle& a, Vehicle& b, double dt);

  int lanes_;
  std::vector<Vehicle> vehicles_;
  std::vector<std::vector<LaneEntry>> lane_index_;  ///< per lane, valid during act()
  std::vector<int> checking_;                       ///< vehicles with check_collisions
};

/// Upstream's utils.wrap_to_pi: ((x + pi) mod 2 pi) - pi with numpy's floored modulo.
double wrap_to_pi(double x);
/// numpy's floored remainder (np.remainder / Python %) for doubles.
double floored_mod(double a, double b);

}  // namespace mdqn::envs::highway
