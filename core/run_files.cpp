#include "core/run_files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "util/json_text.h"

namespace mdqn::core {

using util::json_number;
using util::json_string;

namespace fs = std::filesystem;

void write_file_atomic(const std::string& path, const std::string& text) {
  const fs::path target(path);
  const fs::path tmp = target.parent_path() / ("." + target.filename().string() + ".tmp");
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write " + tmp.string());
  size_t off = 0;
  while (off < text.size()) {
    const ssize_t n = ::write(fd, text.data() + off, text.size() - off);
    if (n <= 0) {
      ::close(fd);
      throw std::runtime_error("error writing " + tmp.string());
    }
    off += static_cast<size_t>(n);
  }
  ::fsync(fd);
  ::close(fd);
  fs::rename(tmp, target);
}

void sync_path(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw std::runtime_error("cannot open " + path + " to sync it");
  ::fsync(fd);
  ::close(fd);
}

std::string RunSummary::to_json() const {
  std::ostringstream os;
  os << "{\"env\": " << json_string(env) << ", \"model\": " << json_string(model)
     << ", \"variant\": " << json_string(variant) << ", \"clip\": " << json_number(clip)
     << ", \"seed\": " << seed << ",\n \"steps\": " << steps << ", \"metrics\": {";
  bool first = true;
  for (const auto& kv : metrics) {
    os << (first ? "" : ", ") << json_string(kv.first) << ": " << json_number(kv.second);
    first = false;
  }
  os << "},\n \"wall_seconds\": " << json_number(wall_seconds) << "}\n";
  return os.str();
}

const char* MetricsCsv::header() {
  return "step,episode,episode_return,smoothed_return,episode_length,td_loss,smoothed_td_loss,epsilon,beta,sps";
}

MetricsCsv::MetricsCsv(std::string path, double flush_seconds, Start start)
    : path_(std::move(path)), flush_seconds_(flush_seconds) {
  const int flags = O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC | (start == Start::kFresh ? O_TRUNC : 0);
  fd_ = ::open(path_.c_str(), flags, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot write " + path_ + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0 || st.st_size == 0) {
    try {
      write_all(std::string(header()) + "\n");
    } catch (...) {
      ::close(fd_);
      throw;
    }
    return;
  }
  std::ifstream in(path_);
  std::string first;
  std::getline(in, first);
  if (first != header()) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(path_ + ":1: expected the header " + header() + ", got '" + first +
                             "' (rows of another writer?); pass --fresh to start the run over");
  }
}

MetricsCsv::~MetricsCsv() {
  if (fd_ >= 0) ::close(fd_);
}

void MetricsCsv::write_all(const std::string& text) {
  size_t off = 0;
  while (off < text.size()) {
    const ssize_t n = ::write(fd_, text.data() + off, text.size() - off);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw std::runtime_error("cannot append to " + path_ + ": " + std::strerror(errno));
    off += static_cast<size_t>(n);
  }
}

void MetricsCsv::append(const EpisodeRow& r) {
  std::ostringstream os;
  os << std::setprecision(9) << r.step << ',' << r.episode << ',' << r.episode_return << ',' << r.smoothed_return
     << ',' << r.episode_length << ',';
  if (std::isfinite(r.td_loss)) os << r.td_loss;
  os << ',';
  if (std::isfinite(r.smoothed_td_loss)) os << r.smoothed_td_loss;
  os << ',' << r.epsilon << ',' << r.beta << ',' << std::setprecision(6) << r.sps << '\n';
  pending_ += os.str();
  const double since = std::chrono::duration<double>(std::chrono::steady_clock::now() - last_flush_).count();
  if (pending_.size() > (1 << 16) || since >= flush_seconds_) flush();
}

void MetricsCsv::flush() {
  if (pending_.empty()) return;
  write_all(pending_);
  pending_.clear();
  last_flush_ = std::chrono::steady_clock::now();
}

void MetricsCsv::truncate_after(const std::string& path, int64_t step) {
  std::ifstream in(path);
  if (!in) return;
  std::string line, kept = std::string(header()) + "\n";
  bool first = true;
  bool have_prev = false;
  long long prev = 0;
  while (std::getline(in, line)) {
    if (first && line == header()) {
      first = false;
      continue;
    }
    first = false;
    if (line.empty()) continue;
    // A torn last line (killed mid-write) fails to parse and is dropped with the rest, and so is a
    // row that does not follow the one before it.
    char* end = nullptr;
    const long long s = std::strtoll(line.c_str(), &end, 10);
    if (end == line.c_str() || *end != ',' || s > step || (have_prev && s <= prev)) break;
    kept += line + "\n";
    prev = s;
    have_prev = true;
  }
  in.close();
  write_file_atomic(path, kept);
}

namespace {
std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> fields;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    fields.push_back(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}
}  // namespace

EpisodeReturns read_episode_returns(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open (expected the metrics.csv of a run)");
  std::string line;
  if (!std::getline(in, line))
    throw std::runtime_error(path + ":1: empty file, expected the header " + MetricsCsv::header());
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const std::vector<std::string> columns = split_commas(line);
  auto column = [&](const std::string& name) {
    const auto it = std::find(columns.begin(), columns.end(), name);
    if (it == columns.end())
      throw std::runtime_error(path + ":1: header has no column '" + name + "' (expected " + MetricsCsv::header() +
                               "), got '" + line + "'");
    return static_cast<size_t>(it - columns.begin());
  };
  const size_t step_col = column("step"), return_col = column("episode_return");
  EpisodeReturns out;
  for (int64_t lineno = 2; std::getline(in, line); ++lineno) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    const std::string where = path + ":" + std::to_string(lineno) + ": ";
    const std::vector<std::string> fields = split_commas(line);
    if (fields.size() != columns.size())
      throw std::runtime_error(where + "expected " + std::to_string(columns.size()) +
                               " comma-separated fields as in the header, got " + std::to_string(fields.size()) +
                               " in '" + line + "'");
    const std::string& st = fields[step_col];
    int64_t step = 0;
    const auto rs = std::from_chars(st.data(), st.data() + st.size(), step);
    if (st.empty() || rs.ec != std::errc() || rs.ptr != st.data() + st.size())
      throw std::runtime_error(where + "column 'step': expected an integer, got '" + st + "'");
    if (!out.steps.empty() && step <= out.steps.back())
      throw std::runtime_error(where + "column 'step': expected a step after the previous row's " +
                               std::to_string(out.steps.back()) + ", got " + st);
    const std::string& rt = fields[return_col];
    double ret = 0;
    const auto rr = std::from_chars(rt.data(), rt.data() + rt.size(), ret);
    if (rt.empty() || rr.ec != std::errc() || rr.ptr != rt.data() + rt.size())
      throw std::runtime_error(where + "column 'episode_return': expected a number, got '" + rt + "'");
    out.steps.push_back(step);
    out.returns.push_back(ret);
  }
  return out;
}

}  // namespace mdqn::core
