#pragma once
// Reader of the highway-fast-v0 trace files written by scripts/parity/highway_traces.py, and the
// replay that compares our env with them step by step. The format is documented in that script.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace mdqn::test {

struct HighwayTraceStep {
  int64_t action = 0;
  double reward = 0;
  bool terminated = false, truncated = false;
  double x = 0, y = 0, heading = 0, speed = 0;  ///< ego state after the step
  std::vector<float> obs;
};

struct HighwayTraceEpisode {
  uint64_t seed = 0;
  std::string policy;
  std::vector<float> reset_obs;
  std::vector<HighwayTraceStep> steps;
};

struct HighwayTraces {
  std::map<std::string, std::string> options;  ///< upstream config overrides ("C" line)
  std::vector<HighwayTraceEpisode> episodes;
};

/// Parses a trace file; throws std::runtime_error with file:line on a malformed line.
HighwayTraces read_highway_traces(const std::string& path);

/// Largest deviations seen while replaying traces, and how many values matched bit for bit.
struct HighwayParityStats {
  int episodes = 0;
  int steps = 0;
  int flag_mismatches = 0;         ///< terminated / truncated / episode length differences
  double max_obs_diff = 0;
  double max_reward_diff = 0;
  double max_state_diff = 0;       ///< ego x, y, heading, speed
  int64_t values = 0;              ///< obs + reward + state values compared
  int64_t exact_values = 0;        ///< of which bit-identical
  std::string first_failure;       ///< "seed 3 idle step 12: obs[7] 0.1 vs 0.2", empty if none
};

/// Replays every episode on a fresh highway-fast-v0 (reset(seed), then the recorded actions) and
/// records the deviations; a deviation above `tol` is noted in first_failure.
HighwayParityStats replay_highway_traces(const HighwayTraces& traces, double tol);

}  // namespace mdqn::test
