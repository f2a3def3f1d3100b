#include "core/sequence_window.h"

#include <catch2/catch.hpp>

using mdqn::core::SequenceWindow;

TEST_CASE("SequenceWindow: episode start repeats the first observation, then slides", "[core][window]") {
  SequenceWindow w(2, 3);
  w.reset({1, 2});
  CHECK(w.data() == std::vector<float>{1, 2, 1, 2, 1, 2});
  w.push({3, 4});
  CHECK(w.data() == std::vector<float>{1, 2, 1, 2, 3, 4});
  w.push({5, 6});
  w.push({7, 8});
  CHECK(w.data() == std::vector<float>{3, 4, 5, 6, 7, 8});
  w.reset({9, 9});
  CHECK(w.data() == std::vector<float>{9, 9, 9, 9, 9, 9});
}

TEST_CASE("SequenceWindow: zero padding and T = 1", "[core][window]") {
  SequenceWindow z(1, 3, /*zero_pad=*/true);
  z.reset({5});
  CHECK(z.data() == std::vector<float>{0, 0, 5});
  SequenceWindow one(2, 1);
  one.reset({1, 2});
  one.push({3, 4});
  CHECK(one.data() == std::vector<float>{3, 4});
}

TEST_CASE("SequenceWindow: wrong sizes are clear errors", "[core][window]") {
  CHECK_THROWS_WITH(SequenceWindow(0, 3), Catch::Contains("obs_size >= 1"));
  SequenceWindow w(2, 2);
  CHECK_THROWS_WITH(w.reset({1, 2, 3}), "SequenceWindow: expected an observation of 2 floats, got 3");
}
