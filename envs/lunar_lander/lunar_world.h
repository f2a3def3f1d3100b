#pragma once
// The Box2D 2.4.1 world of one LunarLander-v3 episode: terrain, hull, two legs with their
// joints, and the contact listener that sets the game flags.
#include <box2d/box2d.h>

#include <array>
#include <memory>

#include "envs/lunar_lander/lunar_constants.h"

namespace mdqn::envs::lunar {

/// Terrain of one episode, as upstream's reset builds it, in metres.
struct Terrain {
  std::array<double, kChunks> chunk_x{};   ///< 0, 2, ..., 20
  std::array<double, kChunks> smooth_y{};  ///< 0.33 * (h[i-1] + h[i] + h[i+1]), h[-1] = h[11]
  double helipad_x1 = 0.0;                 ///< 8
  double helipad_x2 = 0.0;                 ///< 12
  double helipad_y = 0.0;                  ///< H / 4
};

/// Builds the terrain from the 12 raw heights drawn at reset (each ~U(0, H/2)), in upstream's
/// arithmetic: heights 3..7 are overwritten with helipad_y, then smoothed with the factor 0.33.
Terrain make_terrain(const std::array<double, kChunks + 1>& heights);

/// One episode's physics. Created fresh on every reset (LunarLander-v3's determinism fix), and
/// never copied or moved: the b2World holds a pointer to this object as its contact listener.
class LunarWorld : public b2ContactListener {
 public:
  /// Creates world, moon, hull (with the initial force (fx, fy) applied to its centre) and legs,
  /// in upstream's creation order (it fixes broad-phase proxy ids and so contact order).
  LunarWorld(double gravity, const Terrain& terrain, double fx, double fy);
  ~LunarWorld() override;
  LunarWorld(const LunarWorld&) = delete;
  LunarWorld& operator=(const LunarWorld&) = delete;

  b2World& world() { return world_; }
  const b2World& world() const { return world_; }
  b2Body* moon() const { return moon_; }
  b2Body* hull() const { return hull_; }
  /// legs(0) is upstream's legs[0] (spawned on the +x side, obs[6]); legs(1) the -x leg (obs[7]).
  b2Body* leg(int k) const { return legs_[k]; }
  b2RevoluteJoint* joint(int k) const { return joints_[k]; }

  /// True once the hull has touched the moon (latched for the episode).
  bool game_over() const { return game_over_; }
  /// Upstream's per-leg boolean ground_contact flag (set by BeginContact, cleared by any EndContact).
  bool leg_contact(int k) const { return leg_contact_[k]; }

  void BeginContact(b2Contact* contact) override;
  void EndContact(b2Contact* contact) override;

 private:
  b2World world_;
  b2Body* moon_ = nullptr;
  b2Body* hull_ = nullptr;
  std::array<b2Body*, 2> legs_{};
  std::array<b2RevoluteJoint*, 2> joints_{};
  bool game_over_ = false;
  std::array<bool, 2> leg_contact_{};
};

}  // namespace mdqn::envs::lunar
