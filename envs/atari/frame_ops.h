#pragma once
// Plain C++ grayscale and INTER_AREA resize for uint8 frames, following OpenCV 4's arithmetic
// (fixed-point RGB2GRAY; resizeArea's float weights, row order and rounding), so that a build without
// OpenCV's C++ library (a GPU machine with no package registry) preprocesses Atari frames the same
// way. atari_preprocessing.cpp uses these only when MDQN_HAVE_OPENCV is off.
#include <cstdint>
#include <vector>

namespace mdqn::envs::atari {

/// RGB (h x w x 3) -> luminance (h x w): (9798 R + 19235 G + 3735 B + 2^14) >> 15, as cv::COLOR_RGB2GRAY.
void rgb_to_gray(const uint8_t* rgb, int h, int w, uint8_t* gray);

/// Area-averaging downscale of an (h x w x cn) image to (oh x ow x cn), as cv::resize with
/// INTER_AREA for scale factors >= 1 in both directions (throws std::invalid_argument otherwise).
void resize_area(const uint8_t* src, int h, int w, int cn, uint8_t* dst, int oh, int ow);

}  // namespace mdqn::envs::atari
