#pragma once
// Strict, layered YAML reader: typed reads with rules, key-path tracking, unknown-key rejection and
// `include:` composition, every problem reported with file:line (docs/configuration.md).
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "config/config_error.h"

namespace mdqn::config {

/// One source of keys: a parsed YAML document (or a --set override) with the name of its file.
struct ConfigLayer {
  std::string file;
  YAML::Node node;
};

/// Loads FILE and, recursively, the files its top-level `include:` names (a string or a list,
/// relative to the including file). Returns layers lowest priority first: includes in order, then
/// FILE itself. Broken YAML, missing files and include cycles throw ConfigError.
std::vector<ConfigLayer> load_config_layers(const std::string& file);

/// Parses `key.path=value` (value is YAML, e.g. `agent.lr=1e-4`, `model.kind=mamba`) into a layer
/// of highest priority. Throws ConfigError on a malformed override.
ConfigLayer parse_override(const std::string& assignment);

/// Reads one mapping of a layered config. Later layers override earlier ones key by key; nested
/// mappings merge. Problems are appended to a shared list; `finish()` adds unknown keys and
/// `throw_if_issues()` throws them all at once.
class ConfigReader {
 public:
  explicit ConfigReader(std::vector<ConfigLayer> layers);

  /// Reads `key` into `out` if present (otherwise `out` keeps its default). `rule` may add an issue
  /// message ("expected ..., got ...") by returning a non-empty string.
  void read(const std::string& key, bool& out);
  void read(const std::string& key, int64_t& out, std::function<std::string(int64_t)> rule = {});
  void read(const std::string& key, int& out, std::function<std::string(int64_t)> rule = {});
  void read(const std::string& key, double& out, std::function<std::string(double)> rule = {});
  void read(const std::string& key, std::string& out, std::function<std::string(const std::string&)> rule = {});
  void read(const std::string& key, std::vector<double>& out);
  void read(const std::string& key, std::vector<int64_t>& out);
  void read(const std::string& key, std::vector<std::string>& out);

  /// Reads a string restricted to `choices`.
  void read_choice(const std::string& key, std::string& out, const std::vector<std::string>& choices);

  /// Whether any layer sets `key` here.
  bool has(const std::string& key) const;
  /// Reader for the nested mapping at `key` (empty if absent; a non-mapping is an issue).
  ConfigReader child(const std::string& key);
  /// All keys present in this mapping across layers, in first-seen order.
  std::vector<std::string> keys() const;
  /// Scalar text of `key` (the highest layer's), for maps of free-form options.
  std::optional<std::string> scalar_text(const std::string& key);

  /// Records an issue at `key` (its line if present, else the mapping's).
  void add_issue(const std::string& key, const std::string& message);
  /// Reports every key of this mapping that was never read as unknown, listing the known ones.
  void finish();
  /// Throws ConfigError with every collected issue, if any.
  void throw_if_issues() const;
  const std::vector<ConfigIssue>& issues() const { return *issues_; }

 private:
  ConfigReader(std::vector<ConfigLayer> layers, std::string path, std::shared_ptr<std::vector<ConfigIssue>> issues);
  /// Highest-priority layer holding `key`, or nullptr.
  const ConfigLayer* top(const std::string& key, YAML::Node* node) const;
  std::string path_of(const std::string& key) const;
  void issue_at(const std::string& file, const YAML::Node& node, const std::string& key, const std::string& msg);
  /// File and line an issue about a key absent from every layer points at: this section's last
  /// layer, or the nearest enclosing section's when no file has this section.
  std::pair<std::string, int> absent_key_site() const;
  template <class T, class Rule>
  void read_scalar(const std::string& key, T& out, const char* expected, const Rule& rule);

  std::vector<ConfigLayer> layers_;  // each layer's node is the mapping at path_
  std::string path_;
  std::set<std::string> consumed_;
  std::shared_ptr<std::vector<ConfigIssue>> issues_;
  // Where an issue about an absent key points: the nearest enclosing section that some file has
  // (a cross-key rule on defaults, e.g. n_heads vs d_model with no transformer section).
  std::string home_file_ = "<config>";
  int home_line_ = 0;
};

/// Rule helpers for ConfigReader::read. Each returns "" when the value is acceptable.
std::function<std::string(double)> positive();
std::function<std::string(double)> non_negative();
std::function<std::string(double)> in_range(double lo, double hi);  // closed interval
std::function<std::string(int64_t)> at_least(int64_t lo);
std::function<std::string(int64_t)> int_range(int64_t lo, int64_t hi);

}  // namespace mdqn::config
