#pragma once
// Constants of Gymnasium's LunarLander-v3 (gymnasium/envs/box2d/lunar_lander.py, v1.4.0), in the
// upstream's pixel units where upstream uses pixels.
namespace mdqn::envs::lunar {

inline constexpr double kFps = 50.0;
inline constexpr double kScale = 30.0;  ///< pixels per metre
inline constexpr double kMainEnginePower = 13.0;
inline constexpr double kSideEnginePower = 0.6;
inline constexpr double kInitialRandom = 1000.0;  ///< bound of the initial random force (N)
inline constexpr double kLegAway = 20.0;
inline constexpr double kLegDown = 18.0;
inline constexpr double kLegW = 2.0;  ///< leg box half-extent x (px)
inline constexpr double kLegH = 8.0;  ///< leg box half-extent y (px)
inline constexpr double kLegSpringTorque = 40.0;
inline constexpr double kSideEngineHeight = 14.0;
inline constexpr double kSideEngineAway = 12.0;
inline constexpr double kMainEngineYLocation = 4.0;
inline constexpr double kViewportW = 600.0;
inline constexpr double kViewportH = 400.0;
inline constexpr int kChunks = 11;

/// World size in metres; written as upstream computes them (VIEWPORT / SCALE), in double.
inline constexpr double kW = kViewportW / kScale;
inline constexpr double kH = kViewportH / kScale;

/// Hull polygon, body-local pixels (divide by kScale).
inline constexpr double kLanderPoly[6][2] = {{-14, 17}, {-17, 0}, {-17, -10}, {17, -10}, {17, 0}, {14, 17}};

inline constexpr int kVelocityIterations = 6 * 30;
inline constexpr int kPositionIterations = 2 * 30;

/// Discrete actions.
inline constexpr int kNoop = 0;
inline constexpr int kLeftEngine = 1;  ///< "left orientation engine": pushes toward -x, spins CCW
inline constexpr int kMainEngine = 2;
inline constexpr int kRightEngine = 3;

}  // namespace mdqn::envs::lunar
