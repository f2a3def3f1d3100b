#pragma once
// Reading the per-run summary.json files of a sweep into typed records.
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

/// A run whose process ended without its summary.json (its failed.txt).
struct FailedRun {
  std::string name;    ///< the run folder's name
  std::string reason;  ///< "exit status 1", "killed by signal 9"
};

/// Which runs a sweep directory holds, against the runs its sweep defines.
struct SweepRuns {
  std::vector<RunRecord> runs;          ///< complete runs (summary.json), sorted by path
  std::vector<FailedRun> failed;        ///< run folders with failed.txt and no summary.json
  std::vector<std::string> incomplete;  ///< run directories with neither (unfinished, or still running)
  std::vector<std::string> missing;     ///< names in expected_runs.txt without a run folder
  std::vector<std::string> unexpected;  ///< run folders not in expected_runs.txt (read all the same)
  /// Whether <sweep_dir>/expected_runs.txt gave the expected runs; else they are the run folders
  /// present.
  bool expected_listed = false;
  size_t total = 0;  ///< expected runs and unexpected folders
  bool complete() const { return failed.empty() && incomplete.empty() && missing.empty(); }
};

/// Reads <sweep_dir>/runs/*/summary.json and classifies the expected runs (expected_runs.txt) as
/// complete, failed, incomplete or missing. Throws std::runtime_error if runs/ is missing or holds no
/// run directory while no run is expected, if any summary.json is broken, and, unless
/// `allow_incomplete`, if any run is not complete: the message names them by kind
/// (sweep_completeness.h) and suggests rerunning `mdqn sweep` or --allow-incomplete.
SweepRuns load_sweep_runs(const std::string& sweep_dir, bool allow_incomplete);

/// The value of `metric` in a run; throws std::runtime_error naming the file when it is null, and
/// listing the metrics the file has when absent.
double metric_of(const RunRecord& run, const std::string& metric);

}  // namespace mdqn::experiments
