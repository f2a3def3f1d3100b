// Atari preprocessing: OpenCV when the build has it (cv::Mat headers wrap our buffers, nothing is
// reallocated per frame), else the plain C++ ops of frame_ops.h, which give the same frames.
#include "envs/atari/atari_preprocessing.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#ifdef MDQN_HAVE_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#else
#include "envs/atari/frame_ops.h"
#endif

namespace mdqn::envs::atari {

// Without OpenCV the plain C++ ops of frame_ops.h (same arithmetic, same frames) do the work.
bool preprocessing_available() { return true; }

FramePreprocessor::FramePreprocessor(PreprocessConfig config, int in_height, int in_width)
    : config_(config), in_h_(in_height), in_w_(in_width) {
  if (in_h_ <= 0 || in_w_ <= 0)
    throw std::invalid_argument("FramePreprocessor: input size must be positive, got " + std::to_string(in_h_) +
                                "x" + std::to_string(in_w_));
  if (config_.screen_size < 0)
    throw std::invalid_argument("FramePreprocessor: screen_size must be >= 0, got " +
                                std::to_string(config_.screen_size));
  pooled_.resize(static_cast<size_t>(in_h_) * in_w_ * 3);
  gray_.resize(static_cast<size_t>(in_h_) * in_w_);
}

std::vector<int64_t> FramePreprocessor::output_shape() const {
  const int64_t h = config_.screen_size > 0 ? config_.screen_size : in_h_;
  const int64_t w = config_.screen_size > 0 ? config_.screen_size : in_w_;
  if (config_.grayscale) return {h, w};
  return {h, w, 3};
}

int64_t FramePreprocessor::output_size() const {
  int64_t n = 1;
  for (int64_t d : output_shape()) n *= d;
  return n;
}

void FramePreprocessor::apply(const uint8_t* rgb, uint8_t* out) {
  const size_t in_bytes = static_cast<size_t>(in_h_) * in_w_ * 3;
  if (!config_.grayscale && config_.screen_size == 0) {
    std::copy(rgb, rgb + in_bytes, out);
    return;
  }
#ifdef MDQN_HAVE_OPENCV
  // cv::Mat over const input: OpenCV only reads `src`, the const_cast never leads to a write.
  const cv::Mat src(in_h_, in_w_, CV_8UC3, const_cast<uint8_t*>(rgb));
  const int side = config_.screen_size;
  if (config_.grayscale) {
    if (side == 0) {
      cv::Mat dst(in_h_, in_w_, CV_8UC1, out);
      cv::cvtColor(src, dst, cv::COLOR_RGB2GRAY);
      return;
    }
    cv::Mat gray(in_h_, in_w_, CV_8UC1, gray_.data());
    cv::cvtColor(src, gray, cv::COLOR_RGB2GRAY);
    cv::Mat dst(side, side, CV_8UC1, out);
    cv::resize(gray, dst, cv::Size(side, side), 0, 0, cv::INTER_AREA);
  } else {
    cv::Mat dst(side, side, CV_8UC3, out);
    cv::resize(src, dst, cv::Size(side, side), 0, 0, cv::INTER_AREA);
  }
#else
  const int side = config_.screen_size;
  if (config_.grayscale) {
    if (side == 0) return rgb_to_gray(rgb, in_h_, in_w_, out);
    rgb_to_gray(rgb, in_h_, in_w_, gray_.data());
    resize_area(gray_.data(), in_h_, in_w_, 1, out, side, side);
  } else {
    resize_area(rgb, in_h_, in_w_, 3, out, side, side);
  }
#endif
}

void FramePreprocessor::apply_max(const uint8_t* rgb, const uint8_t* prev_rgb, uint8_t* out) {
  for (size_t i = 0; i < pooled_.size(); ++i) pooled_[i] = std::max(rgb[i], prev_rgb[i]);
  apply(pooled_.data(), out);
}

}  // namespace mdqn::envs::atari
