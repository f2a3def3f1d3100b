#include "core/progress.h"

#include <unistd.h>

#include <cstdio>
#include <sstream>

#include "core/logging.h"

namespace mdqn::core {

Progress::Progress(std::string label, int64_t total, std::string unit, double log_interval_s)
    : label_(std::move(label)), unit_(std::move(unit)), total_(total < 1 ? 1 : total),
      log_interval_s_(log_interval_s), tty_(isatty(fileno(stdout)) != 0),
      start_(std::chrono::steady_clock::now()), last_print_(start_) {}

Progress::~Progress() {
  if (tty_ && !finished_ && done_ > 0) std::fputc('\n', stdout);
}

std::string Progress::format_duration(double s) {
  if (s < 0 || s != s) return "?";
  const auto total = static_cast<int64_t>(s + 0.5);
  char buf[32];
  if (total >= 3600) std::snprintf(buf, sizeof buf, "%lldh%02lldm", (long long)(total / 3600), (long long)(total % 3600 / 60));
  else if (total >= 60) std::snprintf(buf, sizeof buf, "%lldm%02llds", (long long)(total / 60), (long long)(total % 60));
  else std::snprintf(buf, sizeof buf, "%llds", (long long)total);
  return buf;
}

std::string Progress::line(int64_t done, const std::string& extra) const {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
  const double eta = rate > 0 ? static_cast<double>(total_ - done) / rate : -1.0;
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(1);
  os << label_ << ": " << done << "/" << total_ << " " << unit_ << " ("
     << (100.0 * static_cast<double>(done) / static_cast<double>(total_)) << "%), " << rate << " " << unit_ << "/s, "
     << (done >= total_ ? "took " + format_duration(elapsed) : "ETA " + format_duration(eta));
  if (!extra.empty()) os << ", " << extra;
  return os.str();
}

void Progress::update(int64_t done, const std::string& extra) {
  done_ = done;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_print_).count();
  if (tty_) {
    if (since < 0.1) return;
    std::printf("\r\033[K%s", line(done, extra).c_str());
    std::fflush(stdout);
  } else {
    if (since < log_interval_s_) return;
    log::info("progress", line(done, extra));
  }
  last_print_ = now;
}

void Progress::finish(const std::string& extra) {
  if (finished_) return;
  finished_ = true;
  if (tty_) {
    std::printf("\r\033[K%s\n", line(done_, extra).c_str());
    std::fflush(stdout);
  } else {
    log::info("progress", line(done_, extra));
  }
}

}  // namespace mdqn::core
