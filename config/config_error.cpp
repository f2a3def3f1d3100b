#include "config/config_error.h"

#include <sstream>

namespace mdqn::config {

std::string ConfigIssue::to_string() const {
  std::ostringstream os;
  os << file;
  if (line > 0) os << ':' << line;
  os << ": ";
  if (!path.empty()) os << path << ": ";
  os << message;
  return os.str();
}

namespace {
std::string join_issues(const std::vector<ConfigIssue>& issues) {
  std::ostringstream os;
  for (size_t i = 0; i < issues.size(); ++i) {
    if (i) os << '\n';
    os << issues[i].to_string();
  }
  return os.str();
}
}  // namespace

ConfigError::ConfigError(std::vector<ConfigIssue> issues)
    : std::runtime_error(join_issues(issues)), issues_(std::move(issues)) {}

}  // namespace mdqn::config
