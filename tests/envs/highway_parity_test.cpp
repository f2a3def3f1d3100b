// highway-fast-v0 against traces recorded from the real highway-env 1.12.1
// (scripts/parity/highway_traces.py): golden traces checked in, and a live differential run.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <iostream>

#include "tests/envs/highway_trace.h"

namespace {
void report(const char* what, const mdqn::test::HighwayParityStats& st) {
  std::cout << "highway parity (" << what << "): " << st.episodes << " episodes, " << st.steps << " steps, "
            << st.exact_values << "/" << st.values << " values bit-identical, max |diff| obs " << st.max_obs_diff
            << " reward " << st.max_reward_diff << " ego state " << st.max_state_diff << ", flag mismatches "
            << st.flag_mismatches << "\n";
}

void check(const mdqn::test::HighwayParityStats& st) {
  INFO(st.first_failure);
  CHECK(st.first_failure.empty());
  CHECK(st.flag_mismatches == 0);
  CHECK(st.max_obs_diff <= 1e-6);
  CHECK(st.max_reward_diff <= 1e-6);
  CHECK(st.max_state_diff <= 1e-6);
}
}  // namespace

TEST_CASE("highway-fast-v0: golden upstream traces match to 1e-6 (30 episodes, 5 policies)", "[envs][highway][parity]") {
  const auto eps = mdqn::test::read_highway_traces(std::string(MDQN_SOURCE_DIR) + "/tests/envs/data/highway_golden.txt");
  REQUIRE(eps.episodes.size() == 30);
  const auto st = mdqn::test::replay_highway_traces(eps, 1e-6);
  report("golden", st);
  check(st);
  // The traces were recorded with a libm-exact oracle (see the file header), so we expect bit parity.
  CHECK(st.exact_values == st.values);
}

TEST_CASE("highway-fast-v0: golden traces under a non-default config match (4 lanes, 40 vehicles, 15 Hz)",
          "[envs][highway][parity]") {
  // Recorded with --config lanes_count=4 vehicles_count=40 simulation_frequency=15 duration=20
  // ego_spacing=2 vehicles_density=1.5 high_speed_reward=0.3 (the file's "C" line).
  const auto traces =
      mdqn::test::read_highway_traces(std::string(MDQN_SOURCE_DIR) + "/tests/envs/data/highway_golden_config.txt");
  REQUIRE(traces.episodes.size() == 20);
  REQUIRE(traces.options.at("simulation_frequency") == "15");
  const auto st = mdqn::test::replay_highway_traces(traces, 1e-6);
  report("golden, config", st);
  check(st);
  CHECK(st.exact_values == st.values);
}

TEST_CASE("highway-fast-v0: live differential run against fresh upstream traces", "[.][live][envs][highway][parity]") {
  // Driven by scripts/parity/highway_live_diff.py, which records traces for fresh seeds and points
  // MDQN_HIGHWAY_TRACE at them.
  const char* path = std::getenv("MDQN_HIGHWAY_TRACE");
  if (!path) {
    WARN("MDQN_HIGHWAY_TRACE not set: run scripts/parity/highway_live_diff.py");
    return;
  }
  const auto eps = mdqn::test::read_highway_traces(path);
  REQUIRE(!eps.episodes.empty());
  const auto st = mdqn::test::replay_highway_traces(eps, 1e-6);
  report("live", st);
  check(st);
}
