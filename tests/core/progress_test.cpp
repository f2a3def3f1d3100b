#include "core/progress.h"

#include <catch2/catch.hpp>

TEST_CASE("Progress: durations are formatted for people", "[core][progress]") {
  using mdqn::core::Progress;
  CHECK(Progress::format_duration(42.2) == "42s");
  CHECK(Progress::format_duration(185) == "3m05s");
  CHECK(Progress::format_duration(3720) == "1h02m");
  CHECK(Progress::format_duration(-1) == "?");
}
