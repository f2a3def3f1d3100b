#pragma once
// Configuration problems, collected and reported together as `file:line: key.path: message`.
#include <stdexcept>
#include <string>
#include <vector>

namespace mdqn::config {

/// One problem in a configuration: where it is (file and 1-based line, 0 if unknown) and what.
struct ConfigIssue {
  std::string file;     ///< file name as given by the user, or "--set" for command-line overrides
  int line = 0;         ///< 1-based line of the offending node; 0 when the key is missing
  std::string path;     ///< dotted key path, e.g. "agent.lr"
  std::string message;  ///< "expected a number > 0, got -1"
  std::string to_string() const;
};

/// Thrown once with every issue found (never one at a time), so a user fixes all in one pass.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(std::vector<ConfigIssue> issues);
  const std::vector<ConfigIssue>& issues() const { return issues_; }

 private:
  std::vector<ConfigIssue> issues_;
};

}  // namespace mdqn::config
