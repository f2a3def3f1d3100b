#pragma once
// Logging for people (spdlog behind this interface; metrics for machines go to MetricsWriter).
// spdlog stays out of this header on purpose: PyTorch 2.x bundles a newer fmt than Debian's spdlog
// needs, so no translation unit that includes torch should see spdlog headers (shared/gpu/README).
#include <memory>
#include <string>

namespace mdqn::core::log {

enum class Level { kTrace, kDebug, kInfo, kWarn, kError, kOff };

/// Parses "trace", "debug", "info", "warn", "error", "off"; throws std::invalid_argument otherwise.
Level parse_level(const std::string& name);

/// Sets the console level (stderr sink, created on first use). Thread-safe.
void set_level(Level level);

/// Adds a file sink (all levels >= debug) writing to `path`, e.g. <run>/train.log; replaces any
/// previous file sink.
void open_file(const std::string& path);
/// Flushes and drops the file sink.
void close_file();

/// Writes one message from the named component ("replay", "trainer", ...).
void write(Level level, const std::string& component, const std::string& message);

/// The log of one run of a population: its own file (<run>/train.log, levels >= debug) plus the
/// shared console, where each line carries the run's name when `tag` is set (several runs in one
/// process). Thread-safe.
class RunLog {
 public:
  RunLog(const std::string& path, std::string tag);
  ~RunLog();
  RunLog(const RunLog&) = delete;
  RunLog& operator=(const RunLog&) = delete;
  void write(Level level, const std::string& component, const std::string& message);
  void info(const std::string& c, const std::string& m) { write(Level::kInfo, c, m); }
  void warn(const std::string& c, const std::string& m) { write(Level::kWarn, c, m); }
  void error(const std::string& c, const std::string& m) { write(Level::kError, c, m); }
  void flush();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

inline void debug(const std::string& c, const std::string& m) { write(Level::kDebug, c, m); }
inline void info(const std::string& c, const std::string& m) { write(Level::kInfo, c, m); }
inline void warn(const std::string& c, const std::string& m) { write(Level::kWarn, c, m); }
inline void error(const std::string& c, const std::string& m) { write(Level::kError, c, m); }

}  // namespace mdqn::core::log
