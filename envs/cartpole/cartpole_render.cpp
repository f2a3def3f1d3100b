// CartPole-v1 top view for videos: upstream's rgb_array layout (600 x 400, 125 px/m, cart 50 x 30
// px centred 100 px above the bottom edge, pole 10 x 125 px pivoting 7.5 px above the cart's centre,
// track line at the cart's height), filled shapes without antialiasing. Plain C++, no OpenCV.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "envs/cartpole/cartpole.h"

namespace mdqn::envs {

namespace {

constexpr int kWidth = 600;
constexpr int kHeight = 400;

struct Point {
  double x, y;  // pixels, y up from the bottom edge
};

struct Canvas {
  std::vector<uint8_t> rgb = std::vector<uint8_t>(static_cast<size_t>(kWidth) * kHeight * 3, 255);

  void put(int x, int y, const std::array<uint8_t, 3>& c) {
    if (x < 0 || x >= kWidth || y < 0 || y >= kHeight) return;
    uint8_t* p = &rgb[(static_cast<size_t>(kHeight - 1 - y) * kWidth + x) * 3];  // row 0 is the top
    p[0] = c[0];
    p[1] = c[1];
    p[2] = c[2];
  }

  /// Fills the convex polygon `v` (either winding): pixels whose centre lies inside or on an edge.
  void fill_convex(const std::array<Point, 4>& v, const std::array<uint8_t, 3>& c) {
    double x0 = v[0].x, x1 = v[0].x, y0 = v[0].y, y1 = v[0].y;
    for (const Point& p : v) {
      x0 = std::min(x0, p.x), x1 = std::max(x1, p.x);
      y0 = std::min(y0, p.y), y1 = std::max(y1, p.y);
    }
    if (!(std::isfinite(x0) && std::isfinite(x1) && std::isfinite(y0) && std::isfinite(y1))) return;
    // Clipped to the canvas, so a cart far off screen costs nothing.
    const int xa = static_cast<int>(std::max(0.0, std::floor(x0)));
    const int xb = static_cast<int>(std::min(kWidth - 1.0, std::ceil(x1)));
    const int ya = static_cast<int>(std::max(0.0, std::floor(y0)));
    const int yb = static_cast<int>(std::min(kHeight - 1.0, std::ceil(y1)));
    for (int y = ya; y <= yb; ++y) {
      for (int x = xa; x <= xb; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        bool pos = false, neg = false;
        for (size_t i = 0; i < v.size(); ++i) {
          const Point& a = v[i];
          const Point& b = v[(i + 1) % v.size()];
          const double cross = (b.x - a.x) * (py - a.y) - (b.y - a.y) * (px - a.x);
          pos = pos || cross > 0;
          neg = neg || cross < 0;
        }
        if (!(pos && neg)) put(x, y, c);
      }
    }
  }

  void fill_circle(int cx, int cy, int radius, const std::array<uint8_t, 3>& c) {
    for (int dy = -radius; dy <= radius; ++dy)
      for (int dx = -radius; dx <= radius; ++dx)
        if (dx * dx + dy * dy <= radius * radius) put(cx + dx, cy + dy, c);
  }
};

}  // namespace

RgbImage CartPole::render_rgb_image() const {
  if (!has_state_) throw std::logic_error("CartPole-v1: render_rgb_image() called before reset()");
  const double scale = kWidth / (2 * cartpole::kXThreshold);
  const double pole_width = 10.0, pole_len = scale * (2 * cartpole::kLength);
  const double cart_width = 50.0, cart_height = 30.0, axle_offset = cart_height / 4.0;
  const double cart_x = state_[0] * scale + kWidth / 2.0;
  const double cart_y = 100.0;
  Canvas canvas;
  canvas.fill_convex({{{cart_x - cart_width / 2, cart_y - cart_height / 2},
                       {cart_x - cart_width / 2, cart_y + cart_height / 2},
                       {cart_x + cart_width / 2, cart_y + cart_height / 2},
                       {cart_x + cart_width / 2, cart_y - cart_height / 2}}},
                     {0, 0, 0});
  // The pole's corners rotated clockwise by theta about the pivot (theta > 0 leans right).
  const double c = std::cos(state_[2]), s = std::sin(state_[2]);
  const double l = -pole_width / 2, r = pole_width / 2, t = pole_len - pole_width / 2, b = -pole_width / 2;
  std::array<Point, 4> pole{{{l, b}, {l, t}, {r, t}, {r, b}}};
  for (Point& p : pole) p = {p.x * c + p.y * s + cart_x, -p.x * s + p.y * c + cart_y + axle_offset};
  canvas.fill_convex(pole, {202, 152, 101});
  if (std::abs(cart_x) < 1e6)
    canvas.fill_circle(static_cast<int>(cart_x), static_cast<int>(cart_y + axle_offset),
                       static_cast<int>(pole_width / 2), {129, 132, 203});
  for (int x = 0; x < kWidth; ++x) canvas.put(x, static_cast<int>(cart_y), {0, 0, 0});
  RgbImage image;
  image.width = kWidth;
  image.height = kHeight;
  image.pixels = std::move(canvas.rgb);
  return image;
}

}  // namespace mdqn::envs
