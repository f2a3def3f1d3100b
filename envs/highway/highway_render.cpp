#include "envs/highway/highway_render.h"

#include <cmath>
#include <stdexcept>
#include <string>

#ifdef MDQN_HAVE_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#endif

namespace mdqn::envs::highway {

#ifdef MDQN_HAVE_OPENCV
bool can_render() { return true; }

std::vector<uint8_t> render_rgb(const HighwayEnv& env, int width, int height, double scaling) {
  if (width <= 0 || height <= 0 || !(scaling > 0))
    throw std::invalid_argument("render_rgb: expected width, height and scaling > 0, got " + std::to_string(width) +
                                " x " + std::to_string(height) + " at " + std::to_string(scaling) + " px/m");
  cv::Mat img(height, width, CV_8UC3, cv::Scalar(100, 100, 100));
  const auto& vs = env.vehicles();
  const Vehicle& ego = vs[0];
  // World -> pixel: the ego sits at (0.3 W, 0.5 H), as upstream's centering_position.
  const double ox = ego.x - 0.3 * width / scaling, oy = ego.y - 0.5 * height / scaling;
  auto px = [&](double x, double y) { return cv::Point2f(static_cast<float>((x - ox) * scaling), static_cast<float>((y - oy) * scaling)); };
  const int lanes = env.config().lanes_count;
  const double x0 = ox, x1 = ox + width / scaling;
  for (int i = 0; i <= lanes; ++i) {
    const double y = (i - 0.5) * k::kLaneWidth;
    const bool edge = i == 0 || i == lanes;
    if (edge) {
      cv::line(img, px(x0, y), px(x1, y), cv::Scalar(255, 255, 255), 2);
    } else {
      // Striped lines: 5 m dashes every 10 m, anchored to world x so that they scroll.
      for (double x = std::floor(x0 / 10.0) * 10.0; x < x1; x += 10.0)
        cv::line(img, px(x, y), px(x + 5.0, y), cv::Scalar(255, 255, 255), 1);
    }
  }
  for (size_t i = vs.size(); i-- > 0;) {
    const Vehicle& v = vs[i];
    const cv::RotatedRect box(px(v.x, v.y), cv::Size2f(static_cast<float>(k::kLength * scaling), static_cast<float>(k::kWidth * scaling)),
                              static_cast<float>(v.heading * 180.0 / 3.141592653589793));
    cv::Point2f corners[4];
    box.points(corners);
    std::vector<cv::Point> poly(corners, corners + 4);
    const cv::Scalar color = v.crashed ? cv::Scalar(255, 100, 100) : v.is_ego ? cv::Scalar(50, 200, 0) : cv::Scalar(200, 200, 0);
    cv::fillConvexPoly(img, poly, color, cv::LINE_AA);
    cv::polylines(img, poly, true, cv::Scalar(60, 60, 60), 1, cv::LINE_AA);
  }
  return std::vector<uint8_t>(img.data, img.data + img.total() * img.elemSize());
}
#else
bool can_render() { return false; }

std::vector<uint8_t> render_rgb(const HighwayEnv&, int, int, double) {
  throw std::runtime_error("render_rgb: this build has no OpenCV (configure with MDQN_WITH_RENDER=ON)");
}
#endif

bool HighwayEnv::has_rgb_render() const { return can_render(); }

RgbImage HighwayEnv::render_rgb_image() const {
  RgbImage image;
  image.width = 600;
  image.height = 150;
  image.pixels = render_rgb(*this, image.width, image.height);
  return image;
}

}  // namespace mdqn::envs::highway
