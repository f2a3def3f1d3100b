// See frame_ops.h. The weight table and the accumulation order mirror OpenCV's resizeArea_ (float
// accumulation, then rounding to nearest even): the same 84x84 frames as the OpenCV build.
#include "envs/atari/frame_ops.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace mdqn::envs::atari {

void rgb_to_gray(const uint8_t* rgb, int h, int w, uint8_t* gray) {
  const int64_t n = static_cast<int64_t>(h) * w;
  for (int64_t i = 0; i < n; ++i) {
    const int r = rgb[3 * i], g = rgb[3 * i + 1], b = rgb[3 * i + 2];
    gray[i] = static_cast<uint8_t>((r * 9798 + g * 19235 + b * 3735 + (1 << 14)) >> 15);
  }
}

namespace {

struct AreaTap {
  int di, si;
  float alpha;
};

// One axis: which source pixels feed each destination pixel, with what weight.
std::vector<AreaTap> area_taps(int ssize, int dsize, double scale) {
  std::vector<AreaTap> tab;
  for (int dx = 0; dx < dsize; ++dx) {
    const double fsx1 = dx * scale, fsx2 = fsx1 + scale;
    const double cell = std::min(scale, ssize - fsx1);
    int sx1 = static_cast<int>(std::ceil(fsx1)), sx2 = static_cast<int>(std::floor(fsx2));
    sx2 = std::min(sx2, ssize - 1);
    sx1 = std::min(sx1, sx2);
    if (sx1 - fsx1 > 1e-3) tab.push_back({dx, sx1 - 1, static_cast<float>((sx1 - fsx1) / cell)});
    for (int sx = sx1; sx < sx2; ++sx) tab.push_back({dx, sx, static_cast<float>(1.0 / cell)});
    if (fsx2 - sx2 > 1e-3)
      tab.push_back({dx, sx2, static_cast<float>(std::min(std::min(fsx2 - sx2, 1.0), cell) / cell)});
  }
  return tab;
}

uint8_t round_u8(float v) {
  const long r = std::lrint(v);  // round half to even, as cvRound
  return static_cast<uint8_t>(std::clamp<long>(r, 0, 255));
}

}  // namespace

void resize_area(const uint8_t* src, int h, int w, int cn, uint8_t* dst, int oh, int ow) {
  if (oh <= 0 || ow <= 0 || oh > h || ow > w)
    throw std::invalid_argument("resize_area: only downscaling is supported, got " + std::to_string(h) + "x" +
                                std::to_string(w) + " -> " + std::to_string(oh) + "x" + std::to_string(ow));
  // OpenCV takes the scale as 1 / (dsize / ssize), in double.
  const double sx = 1.0 / (static_cast<double>(ow) / w), sy = 1.0 / (static_cast<double>(oh) / h);
  const std::vector<AreaTap> xt = area_taps(w, ow, sx), yt = area_taps(h, oh, sy);
  std::vector<float> buf(static_cast<size_t>(ow) * cn), sum(buf.size(), 0.f);
  int prev_dy = yt.empty() ? 0 : yt.front().di;
  for (const AreaTap& y : yt) {
    const uint8_t* row = src + static_cast<size_t>(y.si) * w * cn;
    std::fill(buf.begin(), buf.end(), 0.f);
    for (const AreaTap& x : xt)
      for (int c = 0; c < cn; ++c) buf[x.di * cn + c] += row[x.si * cn + c] * x.alpha;
    if (y.di != prev_dy) {
      uint8_t* out = dst + static_cast<size_t>(prev_dy) * ow * cn;
      for (size_t i = 0; i < buf.size(); ++i) out[i] = round_u8(sum[i]), sum[i] = y.alpha * buf[i];
      prev_dy = y.di;
    } else {
      for (size_t i = 0; i < buf.size(); ++i) sum[i] += y.alpha * buf[i];
    }
  }
  uint8_t* out = dst + static_cast<size_t>(prev_dy) * ow * cn;
  for (size_t i = 0; i < buf.size(); ++i) out[i] = round_u8(sum[i]);
}

}  // namespace mdqn::envs::atari
