#pragma once
// `mdqn rescore`: recomputes the TensorBoard-smoothed scores (core/score_metrics.h) of finished runs
// from their metrics.csv and config.yaml, and rewrites their summary.json with them, every other key
// and value kept (docs/statistics.md, "Score metrics").
#include <string>
#include <vector>

#include "core/run_files.h"
#include "core/score_metrics.h"

namespace mdqn::experiments {

/// Rebuilds the RunSummary that wrote a summary.json. Lossless for any file the trainer writes:
/// to_json() of the result reproduces the file byte for byte. Throws std::invalid_argument naming
/// `source` for malformed JSON, a missing or unknown top-level key (RunSummary could not keep it), a
/// value of the wrong type, a seed or steps that is not an integer within +-2^53, or a string with a
/// control character.
core::RunSummary parse_run_summary(const std::string& text, const std::string& source);

/// What rescoring one finished run gives.
struct RescoredRun {
  std::string dir;
  core::ScoreMetrics scores{};
  std::string status;    ///< "added" (summary.json lacked a score), "updated" (a score changed), "unchanged"
  std::string new_text;  ///< the summary.json to write (equal to the file's text when unchanged)
};

struct RescorePlan {
  std::vector<RescoredRun> runs;        ///< finished runs, in the order found (sweeps: sorted by name)
  std::vector<std::string> incomplete;  ///< run directories without summary.json, skipped
};

/// Reads every run below `paths` (each a run directory with summary.json, metrics.csv and config.yaml,
/// or a sweep directory with runs/*/) and computes its new summary.json; writes nothing. Throws
/// std::invalid_argument naming the file (and line) for a path that is neither, a finished run without
/// metrics.csv or config.yaml, a malformed metrics.csv row or summary.json, a config.yaml whose
/// run.total_steps differs from the summary's steps or is below a row's step. A config.yaml that does
/// not load throws its config::ConfigError.
RescorePlan plan_rescore(const std::vector<std::string>& paths);

/// Writes the summary.json of every run of `plan` that is not "unchanged" (core::write_file_atomic).
void apply_rescore(const RescorePlan& plan);

}  // namespace mdqn::experiments
