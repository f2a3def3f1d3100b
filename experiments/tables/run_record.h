#pragma once
// Reading the per-run summary.json files of a sweep (architecture.md §3.4) into typed records.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace mdqn::experiments {

/// One completed run: its identity in the sweep grid and its scalar metrics.
struct RunRecord {
  std::string path;     ///< the summary.json file it was read from
  std::string env;      ///< "highway-fast-v0"
  std::string model;    ///< encoder kind: "mamba", "lstm", "transformer", "dqn" (or a baseline name)
  std::string variant;  ///< "full", "no_per", "no_encoder", "last_state"
  double clip = 0;      ///< gradient-norm clip; 0 means clipping off
  int64_t seed = 0;
  int64_t steps = 0;
  std::map<std::string, double> metrics;  ///< "mean_smoothed_return" -> 20.9, ...
  std::vector<std::string> null_metrics;  ///< metrics written as null (the run could not compute them)
  double wall_seconds = 0;
};

/// Parses one summary.json. Throws std::runtime_error naming the file for a missing file, malformed
/// JSON (with line:column), a missing key or a value of the wrong type ("key 'clip': expected a
/// number, got string"). Unknown keys are allowed (keys may be added, never renamed).
RunRecord read_run_record(const std::string& path);

/// Which runs a sweep directory holds.
struct SweepRuns {
  std::vector<RunRecord> runs;        ///< completed runs, sorted by path
  std::vector<std::string> incomplete; ///< run directories without a summary.json
};

/// Reads <sweep_dir>/runs/*/summary.json. Throws std::runtime_error if runs/ is missing or holds no
/// run directory, if any summary.json is broken, and, unless `allow_incomplete`, if a run directory
/// has no summary.json yet (the message names it and suggests --allow-incomplete).
SweepRuns load_sweep_runs(const std::string& sweep_dir, bool allow_incomplete);

/// The value of `metric` in a run; throws std::runtime_error naming the file when it is null, and
/// listing the metrics the file has when absent.
double metric_of(const RunRecord& run, const std::string& metric);

}  // namespace mdqn::experiments
