// LunarLander-v3 RGB render: terrain from the env's Terrain, bodies from their Box2D polygons.
#include "envs/lunar_lander/lunar_render.h"

#include <cmath>
#include <stdexcept>

#ifdef MDQN_HAVE_OPENCV
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#endif

namespace mdqn::envs::lunar {

#ifdef MDQN_HAVE_OPENCV
namespace {

// World metres (y up) -> image pixels (y down).
cv::Point px(double x, double y) {
  return {static_cast<int>(std::lround(x * kScale)), static_cast<int>(std::lround(kViewportH - y * kScale))};
}

void draw_body(cv::Mat& img, const b2Body* body, const cv::Scalar& fill, const cv::Scalar& edge) {
  for (const b2Fixture* f = body->GetFixtureList(); f; f = f->GetNext()) {
    if (f->GetType() != b2Shape::e_polygon) continue;
    const auto* poly = static_cast<const b2PolygonShape*>(f->GetShape());
    std::vector<cv::Point> pts;
    for (int i = 0; i < poly->m_count; ++i) {
      const b2Vec2 v = body->GetWorldPoint(poly->m_vertices[i]);
      pts.push_back(px(v.x, v.y));
    }
    cv::fillConvexPoly(img, pts, fill, cv::LINE_AA);
    cv::polylines(img, pts, true, edge, 1, cv::LINE_AA);
  }
}

}  // namespace

bool can_render() { return true; }

std::vector<uint8_t> render_rgb(const LunarLander& env) {
  // world() is non-const only so that tests can move bodies; rendering just reads it.
  LunarWorld* world = const_cast<LunarLander&>(env).world();
  if (!world) throw std::logic_error("LunarLander render: call reset() before rendering");
  cv::Mat img(static_cast<int>(kViewportH), static_cast<int>(kViewportW), CV_8UC3, cv::Scalar(0, 0, 0));
  const Terrain& t = env.terrain();
  std::vector<cv::Point> ground = {px(0, 0)};
  for (size_t i = 0; i < t.chunk_x.size(); ++i) ground.push_back(px(t.chunk_x[i], t.smooth_y[i]));
  ground.push_back(px(t.chunk_x.back(), 0));
  cv::fillPoly(img, std::vector<std::vector<cv::Point>>{ground}, cv::Scalar(255, 255, 255), cv::LINE_AA);
  for (double x : {t.helipad_x1, t.helipad_x2}) {
    const double y1 = t.helipad_y, y2 = y1 + 50.0 / kScale;
    cv::line(img, px(x, y1), px(x, y2), cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    cv::fillConvexPoly(img, std::vector<cv::Point>{px(x, y2), px(x, y2 - 10.0 / kScale), px(x + 25.0 / kScale, y2 - 5.0 / kScale)},
                       cv::Scalar(204, 204, 0), cv::LINE_AA);
  }
  const cv::Scalar fill(128, 102, 230), edge(77, 77, 128);  // upstream's lander colours, RGB
  draw_body(img, world->leg(0), fill, edge);
  draw_body(img, world->leg(1), fill, edge);
  draw_body(img, world->hull(), fill, edge);
  return std::vector<uint8_t>(img.data, img.data + img.total() * img.elemSize());
}
#else
bool can_render() { return false; }

std::vector<uint8_t> render_rgb(const LunarLander&) {
  throw std::runtime_error("LunarLander render: this mdqn was built without OpenCV");
}
#endif

}  // namespace mdqn::envs::lunar

namespace mdqn::envs {

bool LunarLander::has_rgb_render() const { return lunar::can_render(); }

RgbImage LunarLander::render_rgb_image() const {
  RgbImage image;
  image.width = 600;
  image.height = 400;
  image.pixels = lunar::render_rgb(*this);
  return image;
}

}  // namespace mdqn::envs
