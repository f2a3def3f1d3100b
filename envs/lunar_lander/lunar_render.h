#pragma once
// Optional RGB rendering of a LunarLander-v3 scene (OpenCV drawing), for videos; never needed for
// training. Upstream's viewer layout (600 x 400 px, 30 px/m, y up): black sky, white moon, a
// yellow helipad flag pair, the hull and legs filled purple with their outlines.
#include <cstdint>
#include <vector>

#include "envs/lunar_lander/lunar_lander.h"

namespace mdqn::envs::lunar {

/// Whether this build can render (OpenCV found at configure time).
bool can_render();

/// The current scene as row-major RGB (400, 600, 3). Throws std::logic_error before the first
/// reset, std::runtime_error when built without OpenCV.
std::vector<uint8_t> render_rgb(const LunarLander& env);

}  // namespace mdqn::envs::lunar
