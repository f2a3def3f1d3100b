#pragma once
// Strict reader of EnvOptions for env constructors: typed reads with ranges, unknown keys rejected,
// every problem collected into one EnvOptionError.
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "envs/env.h"

namespace mdqn::envs {

class OptionReader {
 public:
  OptionReader(std::string env_id, const EnvOptions& options) : env_id_(std::move(env_id)), options_(options) {}

  /// Each reads `key` into `out` when present; a bad value records an issue and keeps the default.
  void read(const std::string& key, double& out, double lo, double hi);
  void read(const std::string& key, int64_t& out, int64_t lo, int64_t hi);
  void read(const std::string& key, int& out, int64_t lo, int64_t hi);
  void read(const std::string& key, bool& out);
  void read(const std::string& key, std::vector<double>& out);  ///< "[1, 2]" or "1,2"

  /// Unknown keys become issues; throws EnvOptionError if any issue was recorded.
  void finish();

 private:
  std::string env_id_;
  const EnvOptions& options_;
  std::set<std::string> known_;
  std::vector<OptionIssue> issues_;
};

}  // namespace mdqn::envs
