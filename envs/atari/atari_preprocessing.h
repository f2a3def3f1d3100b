#pragma once
// DQN frame preprocessing on uint8 RGB screens: optional max-pool of the last two frames, OpenCV
// grayscale (COLOR_RGB2GRAY, as Gymnasium 0.29's GrayScaleObservation), then an OpenCV INTER_AREA
// resize (ResizeObservation). Order gray -> resize, as the authors' train_pong.py and SB3's WarpFrame.
// Without OpenCV (MDQN_HAVE_OPENCV off) frame_ops.h does the same arithmetic in plain C++.
#include <cstdint>
#include <vector>

namespace mdqn::envs::atari {

struct PreprocessConfig {
  bool grayscale = true;   ///< RGB -> one luminance channel (0.299 R + 0.587 G + 0.114 B, OpenCV rounding)
  int screen_size = 84;    ///< square output side in pixels; 0 keeps the input size
};

/// Grayscale and resizing are available (OpenCV or frame_ops.h); kept for callers that ask.
bool preprocessing_available();

class FramePreprocessor {
 public:
  /// Throws std::invalid_argument when the input size is not positive.
  FramePreprocessor(PreprocessConfig config, int in_height, int in_width);

  /// Output shape: {side, side} grayscale, {side, side, 3} RGB ({H, W} / {H, W, 3} when screen_size 0).
  std::vector<int64_t> output_shape() const;
  int64_t output_size() const;

  /// Preprocesses one RGB frame (in_height x in_width x 3, row-major) into `out` (output_size() bytes).
  void apply(const uint8_t* rgb, uint8_t* out);
  /// Element-wise max of two RGB frames first (Nature DQN's flicker removal), then apply().
  void apply_max(const uint8_t* rgb, const uint8_t* prev_rgb, uint8_t* out);

 private:
  PreprocessConfig config_;
  int in_h_;
  int in_w_;
  std::vector<uint8_t> pooled_;  // max-pool scratch, in_h x in_w x 3
  std::vector<uint8_t> gray_;    // grayscale scratch before the resize, in_h x in_w
};

}  // namespace mdqn::envs::atari
