// FramePreprocessor: shapes, the raw pass-through, max-pooling and OpenCV's grayscale/INTER_AREA values
// on Pong's palette (background (144,72,17) -> 87).
#include <catch2/catch.hpp>

#include <cstdint>
#include <vector>

#include "envs/atari/atari_preprocessing.h"

using mdqn::envs::atari::FramePreprocessor;
using mdqn::envs::atari::PreprocessConfig;

namespace {
std::vector<uint8_t> solid(int h, int w, uint8_t r, uint8_t g, uint8_t b) {
  std::vector<uint8_t> f(static_cast<size_t>(h) * w * 3);
  for (size_t i = 0; i < f.size(); i += 3) {
    f[i] = r;
    f[i + 1] = g;
    f[i + 2] = b;
  }
  return f;
}
}  // namespace

TEST_CASE("raw preprocessing passes the RGB screen through", "[envs][atari][preprocessing]") {
  FramePreprocessor p({false, 0}, 210, 160);
  CHECK(p.output_shape() == std::vector<int64_t>{210, 160, 3});
  auto in = solid(210, 160, 1, 2, 3);
  in[5] = 200;
  std::vector<uint8_t> out(static_cast<size_t>(p.output_size()));
  p.apply(in.data(), out.data());
  CHECK(out == in);
}

TEST_CASE("grayscale 84x84 maps Pong's palette to OpenCV's gray values", "[envs][atari][preprocessing]") {
  if (!mdqn::envs::atari::preprocessing_available()) {
    WARN("built without OpenCV: grayscale/resize unavailable");
    CHECK_THROWS_AS(FramePreprocessor(PreprocessConfig{}, 210, 160), std::invalid_argument);
    return;
  }
  FramePreprocessor p(PreprocessConfig{}, 210, 160);
  CHECK(p.output_shape() == std::vector<int64_t>{84, 84});
  std::vector<uint8_t> out(84 * 84);
  const auto background = solid(210, 160, 144, 72, 17);
  p.apply(background.data(), out.data());
  CHECK(out == std::vector<uint8_t>(84 * 84, 87));
  const auto agent_paddle = solid(210, 160, 92, 186, 92);
  p.apply(agent_paddle.data(), out.data());
  CHECK(out == std::vector<uint8_t>(84 * 84, 147));

  // INTER_AREA is a box average: a white top half over a black bottom half keeps the edge at row 42.
  auto half = solid(210, 160, 0, 0, 0);
  for (size_t i = 0; i < half.size() / 2; ++i) half[i] = 255;
  p.apply(half.data(), out.data());
  CHECK(out[41 * 84] == 255);
  CHECK(out[42 * 84] == 0);
}

TEST_CASE("max-pooling takes the element-wise max of the two frames", "[envs][atari][preprocessing]") {
  FramePreprocessor p({false, 0}, 2, 2);
  const std::vector<uint8_t> a = {1, 9, 3, 4, 5, 6, 7, 8, 0, 10, 11, 12};
  const std::vector<uint8_t> b = {2, 8, 3, 0, 50, 6, 1, 9, 0, 0, 0, 13};
  std::vector<uint8_t> out(12);
  p.apply_max(a.data(), b.data(), out.data());
  CHECK(out == std::vector<uint8_t>{2, 9, 3, 4, 50, 6, 7, 9, 0, 10, 11, 13});
}

TEST_CASE("preprocessor rejects bad sizes naming the value", "[envs][atari][preprocessing]") {
  CHECK_THROWS_WITH(FramePreprocessor({false, 0}, 0, 160), Catch::Matchers::Contains("0x160"));
  CHECK_THROWS_WITH(FramePreprocessor({false, -3}, 210, 160), Catch::Matchers::Contains("-3"));
}
