#pragma once
// One-line progress display (done/total, rate, ETA). On a TTY it redraws one line in place; when
// stdout is not a TTY (CI, nohup, pipes) it degrades to a log line every `log_interval_s` seconds.
#include <chrono>
#include <cstdint>
#include <string>

namespace mdqn::core {

class Progress {
 public:
  /// `unit` names what is counted ("steps"); total must be >= 1.
  Progress(std::string label, int64_t total, std::string unit = "steps", double log_interval_s = 10.0);
  ~Progress();
  /// Reports `done` items finished; `extra` is appended (e.g. "return 21.3"). Cheap to call often.
  void update(int64_t done, const std::string& extra = "");
  /// Prints the final line (once).
  void finish(const std::string& extra = "");
  /// Formats seconds as "1h02m", "3m05s" or "42s".
  static std::string format_duration(double seconds);

 private:
  std::string line(int64_t done, const std::string& extra) const;
  std::string label_, unit_;
  int64_t total_;
  double log_interval_s_;
  bool tty_;
  bool finished_ = false;
  int64_t done_ = 0;
  std::chrono::steady_clock::time_point start_, last_print_;
};

}  // namespace mdqn::core
