#pragma once
// Optional top-view RGB rendering of a highway scene (OpenCV drawing), for videos and debugging;
// never needed for training. Mirrors upstream's viewer defaults: 600 x 150 px, 5.5 px/m, the ego
// at 30 % of the width and mid-height, ego green, traffic yellow, crashed vehicles red.
#include <cstdint>
#include <vector>

#include "envs/highway/highway_env.h"

namespace mdqn::envs::highway {

/// Whether this build can render (OpenCV found at configure time).
bool can_render();

/// Renders the current scene as row-major RGB (height, width, 3). Throws std::runtime_error when
/// built without OpenCV, std::invalid_argument for a non-positive size.
std::vector<uint8_t> render_rgb(const HighwayEnv& env, int width = 600, int height = 150, double scaling = 5.5);

}  // namespace mdqn::envs::highway
