#pragma once
// Files of a run directory (docs/architecture.md): atomic writes, summary.json, the metrics CSV.
#include <chrono>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace mdqn::core {

/// Writes `text` to `path` atomically: a temp file in the same folder, fsync, rename. A reader never
/// sees a half-written file, and a crash leaves the old file (or none).
void write_file_atomic(const std::string& path, const std::string& text);

/// fsync()s a file or a folder (its entries), so a rename that follows survives a power loss.
void sync_path(const std::string& path);

/// The per-run result. Keys may be added, never renamed.
struct RunSummary {
  std::string env, model, variant;
  double clip = 0.0;
  int64_t seed = 0;
  int64_t steps = 0;
  /// mean_smoothed_return, mean_smoothed_td_loss, final_eval_return, late_smoothed_return,
  /// final_smoothed_return (core/score_metrics.h), episodes, updates; NaN is written as null
  std::map<std::string, double> metrics;
  double wall_seconds = 0.0;
  std::string to_json() const;
};

/// One row of metrics.csv (one per finished episode).
struct EpisodeRow {
  int64_t step = 0, episode = 0;
  double episode_return = 0, smoothed_return = 0;
  int64_t episode_length = 0;
  double td_loss = 0, smoothed_td_loss = 0;  ///< NaN before learning starts (written empty)
  double epsilon = 0, beta = 0, sps = 0;
};

/// Appends rows to <run>/metrics.csv (CleanRL-style column names; header written once). Rows are
/// buffered and written once `flush_seconds` have passed since the last write (or at 64 KiB), so a
/// run that is killed keeps its curve up to then; a resume drops the rows past its checkpoint
/// (truncate_after).
///
/// The file is opened once, by the constructor, and every row goes to that open file (O_APPEND),
/// never to whatever file has the path by then: a writer whose file was removed or replaced (the
/// fresh start of another process) writes into its own unlinked file, not the new one.
class MetricsCsv {
 public:
  enum class Start {
    kContinue,  ///< keep the file's rows (a resume after truncate_after); header if missing or empty
    kFresh,     ///< a new run: the file is truncated to the header, whatever it held
  };
  static const char* header();
  /// Throws std::runtime_error naming `path` when it cannot be opened, or when kContinue finds a
  /// file whose first line is not header() (its rows would be read under the wrong columns).
  explicit MetricsCsv(std::string path, double flush_seconds = 10.0, Start start = Start::kContinue);
  ~MetricsCsv();
  MetricsCsv(const MetricsCsv&) = delete;
  MetricsCsv& operator=(const MetricsCsv&) = delete;
  void append(const EpisodeRow& row);
  void flush();
  /// Keeps only the header and the rows with step <= `step`, each after the previous row's step
  /// (used on resume from a checkpoint). The result always starts with header(): a first line that
  /// is not the header is treated as a row. A missing file is left missing.
  static void truncate_after(const std::string& path, int64_t step);

 private:
  void write_all(const std::string& text);
  std::string path_;
  double flush_seconds_;
  int fd_ = -1;
  std::string pending_;
  std::chrono::steady_clock::time_point last_flush_ = std::chrono::steady_clock::now();
};

/// The step and episode_return columns of a metrics.csv, one entry per row in file order.
struct EpisodeReturns {
  std::vector<int64_t> steps;   ///< env step at which each episode ended (increasing)
  std::vector<double> returns;  ///< its undiscounted return
};

/// Reads the `step` and `episode_return` columns of a metrics.csv written by MetricsCsv (the columns
/// are found by name in the header line; empty lines are skipped). Throws std::runtime_error naming
/// `path` and, for a bad row, its line: a missing file or header column, a row with another number
/// of fields than the header, a step that is not an integer or not after the previous row's, a
/// return that is not a number ("nan" and "inf" are numbers).
EpisodeReturns read_episode_returns(const std::string& path);

}  // namespace mdqn::core
