// Ego collision handling: the swept separating-axis test of highway-env's
// utils.are_polygons_intersecting and RoadObject.handle_collisions.
#include <cmath>
#include <limits>

#include "envs/highway/highway_road.h"

namespace mdqn::envs::highway {

namespace {
struct Point {
  double x, y;
};

// The 5 x 2 m box rotated by the heading, corners in upstream's order and closed by the first one.
void polygon(const Vehicle& v, Point out[5]) {
  const double px[4] = {-k::kLength / 2, -k::kLength / 2, +k::kLength / 2, +k::kLength / 2};
  const double py[4] = {-k::kWidth / 2, +k::kWidth / 2, +k::kWidth / 2, -k::kWidth / 2};
  const double c = v.cos_h, s = v.sin_h;
  for (int i = 0; i < 4; ++i) out[i] = {c * px[i] + -s * py[i] + v.x, s * px[i] + c * py[i] + v.y};
  out[4] = out[0];
}

void project(const Point p[5], double nx, double ny, double& lo, double& hi) {
  lo = hi = p[0].x * nx + p[0].y * ny;
  for (int i = 1; i < 5; ++i) {
    const double d = p[i].x * nx + p[i].y * ny;
    if (d < lo) lo = d;
    if (d > hi) hi = d;
  }
}

double interval_distance(double min_a, double max_a, double min_b, double max_b) {
  return min_a < min_b ? min_b - max_a : min_a - max_b;
}

Point centroid(const Point p[5]) {
  return {(((p[0].x + p[1].x) + p[2].x) + p[3].x) / 4.0, (((p[0].y + p[1].y) + p[2].y) + p[3].y) / 4.0};
}

struct SatResult {
  bool intersecting = true;
  bool will_intersect = true;
  double tx = 0, ty = 0;
};

SatResult are_polygons_intersecting(const Point a[5], const Point b[5], Point da, Point db) {
  SatResult r;
  double min_distance = std::numeric_limits<double>::infinity();
  double axis_x = 0, axis_y = 0;
  const Point* polys[2] = {a, b};
  for (const Point* poly : polys) {
    for (int e = 0; e < 4; ++e) {
      const Point p1 = poly[e], p2 = poly[e + 1];
      double nx = -p2.y + p1.y, ny = p2.x - p1.x;
      const double norm = std::sqrt(nx * nx + ny * ny);
      nx /= norm;
      ny /= norm;
      double min_a, max_a, min_b, max_b;
      project(a, nx, ny, min_a, max_a);
      project(b, nx, ny, min_b, max_b);
      if (interval_distance(min_a, max_a, min_b, max_b) > 0) r.intersecting = false;
      // Sweep A's interval by the relative displacement over the next frame.
      const double vp = nx * (da.x - db.x) + ny * (da.y - db.y);
      if (vp < 0) min_a += vp;
      else max_a += vp;
      const double distance = interval_distance(min_a, max_a, min_b, max_b);
      if (distance > 0) r.will_intersect = false;
      if (!r.intersecting && !r.will_intersect) break;
      if (std::abs(distance) < min_distance) {
        min_distance = std::abs(distance);
        const Point ca = centroid(a), cb = centroid(b);
        const double dx = ca.x - cb.x, dy = ca.y - cb.y;
        const bool toward_a = dx * nx + dy * ny > 0;
        axis_x = toward_a ? nx : -nx;
        axis_y = toward_a ? ny : -ny;
      }
    }
  }
  if (r.will_intersect) {
    r.tx = min_distance * axis_x;
    r.ty = min_distance * axis_y;
  }
  return r;
}
}  // namespace

void Road::handle_collision(Vehicle& a, Vehicle& b, double dt) {
  // Cheap reject on the centre distance; only A's speed widens it (upstream's _is_colliding).
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double diagonal = std::sqrt(k::kLength * k::kLength + k::kWidth * k::kWidth);
  if (std::sqrt(dx * dx + dy * dy) > (diagonal + diagonal) / 2 + a.speed * dt) return;
  Point pa[5], pb[5];
  polygon(a, pa);
  polygon(b, pb);
  const SatResult r = are_polygons_intersecting(pa, pb, {a.vx * dt, a.vy * dt}, {b.vx * dt, b.vy * dt});
  if (r.will_intersect) {
    // Applied at the next integration, which also marks the vehicle crashed (quirk Q10).
    a.has_impact = b.has_impact = true;
    a.impact_x = r.tx / 2;
    a.impact_y = r.ty / 2;
    b.impact_x = -r.tx / 2;
    b.impact_y = -r.ty / 2;
  }
  if (r.intersecting) a.crashed = b.crashed = true;
}

}  // namespace mdqn::envs::highway
