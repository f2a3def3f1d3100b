#include "envs/env_options.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

namespace mdqn::envs {

namespace {
bool parse_double(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && std::isfinite(v);
}
std::string range_text(double lo, double hi) {
  std::ostringstream os;
  os << "[" << lo << ", " << hi << "]";
  return os.str();
}
}  // namespace

void OptionReader::read(const std::string& key, double& out, double lo, double hi) {
  known_.insert(key);
  auto it = options_.find(key);
  if (it == options_.end()) return;
  double v = 0;
  if (!parse_double(it->second, v) || v < lo || v > hi) {
    issues_.push_back({key, "expected a number in " + range_text(lo, hi) + ", got '" + it->second + "'"});
    return;
  }
  out = v;
}

void OptionReader::read(const std::string& key, int64_t& out, int64_t lo, int64_t hi) {
  known_.insert(key);
  auto it = options_.find(key);
  if (it == options_.end()) return;
  double v = 0;
  if (!parse_double(it->second, v) || std::floor(v) != v || v < static_cast<double>(lo) ||
      v > static_cast<double>(hi)) {
    issues_.push_back({key, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                "], got '" + it->second + "'"});
    return;
  }
  out = static_cast<int64_t>(v);
}

void OptionReader::read(const std::string& key, int& out, int64_t lo, int64_t hi) {
  int64_t v = out;
  read(key, v, lo, hi);
  out = static_cast<int>(v);
}

void OptionReader::read(const std::string& key, bool& out) {
  known_.insert(key);
  auto it = options_.find(key);
  if (it == options_.end()) return;
  if (it->second == "true") out = true;
  else if (it->second == "false") out = false;
  else issues_.push_back({key, "expected true or false, got '" + it->second + "'"});
}

void OptionReader::read(const std::string& key, std::vector<double>& out) {
  known_.insert(key);
  auto it = options_.find(key);
  if (it == options_.end()) return;
  std::string s = it->second;
  for (char& c : s)
    if (c == '[' || c == ']' || c == ',') c = ' ';
  std::istringstream is(s);
  std::vector<double> values;
  for (std::string tok; is >> tok;) {
    double v = 0;
    if (!parse_double(tok, v)) {
      issues_.push_back({key, "expected a list of numbers, got '" + it->second + "'"});
      return;
    }
    values.push_back(v);
  }
  out = values;
}

void OptionReader::finish() {
  std::string known;
  for (const auto& k : known_) known += (known.empty() ? "" : ", ") + k;
  for (const auto& kv : options_)
    if (!known_.count(kv.first)) issues_.push_back({kv.first, "unknown option (known: " + known + ")"});
  if (!issues_.empty()) throw EnvOptionError(env_id_, issues_);
}

}  // namespace mdqn::envs
