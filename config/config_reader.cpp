#include "config/config_reader.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <tuple>

#include "config/yaml_node_info.h"

namespace mdqn::config {

ConfigReader::ConfigReader(std::vector<ConfigLayer> layers)
    : ConfigReader(std::move(layers), "", std::make_shared<std::vector<ConfigIssue>>()) {}

ConfigReader::ConfigReader(std::vector<ConfigLayer> layers, std::string path,
                           std::shared_ptr<std::vector<ConfigIssue>> issues)
    : layers_(std::move(layers)), path_(std::move(path)), issues_(std::move(issues)) {}

std::string ConfigReader::path_of(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

const ConfigLayer* ConfigReader::top(const std::string& key, YAML::Node* node) const {
  for (auto it = layers_.rbegin(); it != layers_.rend(); ++it) {
    if (!it->node.IsMap()) continue;
    YAML::Node n = it->node[key];
    if (n.IsDefined()) {
      if (node) *node = n;
      return &*it;
    }
  }
  return nullptr;
}

bool ConfigReader::has(const std::string& key) const { return top(key, nullptr) != nullptr; }

void ConfigReader::issue_at(const std::string& file, const YAML::Node& node, const std::string& key,
                            const std::string& msg) {
  // Overrides come from the command line: their "file" is the --set argument, with no line.
  const bool from_cli = file.rfind("--set", 0) == 0;
  int line = from_cli ? 0 : yaml_line_of(node);
  // yaml-cpp marks an empty (null) value where the NEXT token starts; name the key's line instead.
  for (const auto& l : layers_)
    if (!from_cli && node.IsNull() && l.file == file && l.node.IsMap())
      for (const auto& kv : l.node)
        if (kv.first.IsScalar() && kv.first.Scalar() == key) line = yaml_line_of(kv.first);
  issues_->push_back({file, line, path_of(key), msg});
}

void ConfigReader::add_issue(const std::string& key, const std::string& message) {
  consumed_.insert(key);
  YAML::Node n;
  if (const ConfigLayer* l = top(key, &n)) {
    issue_at(l->file, n, key, message);
  } else {
    const auto [file, line] = absent_key_site();
    issues_->push_back({file, line, path_of(key), message});
  }
}

template <class T, class Rule>
void ConfigReader::read_scalar(const std::string& key, T& out, const char* expected, const Rule& rule) {
  consumed_.insert(key);
  YAML::Node n;
  const ConfigLayer* l = top(key, &n);
  if (!l) return;
  if (!n.IsScalar()) {
    issue_at(l->file, n, key, std::string("expected ") + expected + ", got " + yaml_describe(n));
    return;
  }
  T value{};
  bool ok = false;
  const std::string& text = n.Scalar();
  if constexpr (std::is_same_v<T, int64_t>) {
    ok = YAML::convert<int64_t>::decode(n, value);
    if (!ok) {
      // Accept integral floating forms users write for step counts (2e4, 20000.0).
      double d = 0;
      if (YAML::convert<double>::decode(n, d) && std::isfinite(d) && std::floor(d) == d &&
          std::fabs(d) < 9.0e15) {
        value = static_cast<int64_t>(d);
        ok = true;
      }
    }
  } else if constexpr (std::is_same_v<T, double>) {
    ok = YAML::convert<double>::decode(n, value) && std::isfinite(value);
  } else if constexpr (std::is_same_v<T, bool>) {
    ok = text == "true" || text == "false";
    value = text == "true";
  } else {
    value = text;
    ok = true;
  }
  if (!ok) {
    issue_at(l->file, n, key, std::string("expected ") + expected + ", got " + yaml_describe(n));
    return;
  }
  if constexpr (!std::is_same_v<T, bool>) {
    if (rule) {
      const std::string msg = rule(value);
      if (!msg.empty()) {
        issue_at(l->file, n, key, "expected " + msg + ", got " + yaml_describe(n));
        return;
      }
    }
  }
  out = value;
}

void ConfigReader::read(const std::string& key, bool& out) {
  read_scalar(key, out, "true or false", nullptr);
}
void ConfigReader::read(const std::string& key, int64_t& out, std::function<std::string(int64_t)> rule) {
  read_scalar(key, out, "an integer", rule);
}
void ConfigReader::read(const std::string& key, int& out, std::function<std::string(int64_t)> rule) {
  int64_t v = out;
  std::function<std::string(int64_t)> bounded = [rule](int64_t x) -> std::string {
    if (x < std::numeric_limits<int>::min() || x > std::numeric_limits<int>::max()) return "a 32-bit integer";
    return rule ? rule(x) : std::string();
  };
  read_scalar(key, v, "an integer", bounded);
  out = static_cast<int>(v);
}
void ConfigReader::read(const std::string& key, double& out, std::function<std::string(double)> rule) {
  read_scalar(key, out, "a finite number", rule);
}
void ConfigReader::read(const std::string& key, std::string& out,
                        std::function<std::string(const std::string&)> rule) {
  read_scalar(key, out, "a string", rule);
}

void ConfigReader::read_choice(const std::string& key, std::string& out, const std::vector<std::string>& choices) {
  std::string all;
  for (const auto& c : choices) all += (all.empty() ? "" : ", ") + c;
  read(key, out, [choices, all](const std::string& v) -> std::string {
    for (const auto& c : choices)
      if (v == c) return "";
    return "one of {" + all + "}";
  });
}

namespace {
template <class T>
void read_list(const std::vector<ConfigLayer>& layers, const std::string& key,
               std::vector<T>& out, const char* what,
               const std::function<void(const std::string&, const YAML::Node&, const std::string&)>& issue) {
  for (auto it = layers.rbegin(); it != layers.rend(); ++it) {
    if (!it->node.IsMap()) continue;
    YAML::Node n = it->node[key];
    if (!n.IsDefined()) continue;
    if (!n.IsSequence()) {
      issue(it->file, n, std::string("expected a list of ") + what + ", got " + yaml_describe(n));
      return;
    }
    std::vector<T> values;
    for (const auto& item : n) {
      T v{};
      bool ok = item.IsScalar() && YAML::convert<T>::decode(item, v);
      if constexpr (std::is_same_v<T, double>) ok = ok && std::isfinite(v);
      if (!ok) {
        issue(it->file, item, std::string("expected a list of ") + what + ", got element " + yaml_describe(item));
        return;
      }
      values.push_back(v);
    }
    out = std::move(values);
    return;
  }
}
}  // namespace

#define MDQN_LIST_ISSUE [this, &key](const std::string& f, const YAML::Node& n, const std::string& m) { issue_at(f, n, key, m); }
void ConfigReader::read(const std::string& key, std::vector<double>& out) {
  consumed_.insert(key);
  read_list<double>(layers_, key, out, "numbers", MDQN_LIST_ISSUE);
}
void ConfigReader::read(const std::string& key, std::vector<int64_t>& out) {
  consumed_.insert(key);
  read_list<int64_t>(layers_, key, out, "integers", MDQN_LIST_ISSUE);
}
void ConfigReader::read(const std::string& key, std::vector<std::string>& out) {
  consumed_.insert(key);
  read_list<std::string>(layers_, key, out, "strings", MDQN_LIST_ISSUE);
}
#undef MDQN_LIST_ISSUE

ConfigReader ConfigReader::child(const std::string& key) {
  consumed_.insert(key);
  std::vector<ConfigLayer> sub;
  for (const auto& l : layers_) {
    if (!l.node.IsMap()) continue;
    YAML::Node n = l.node[key];
    if (!n.IsDefined()) continue;
    if (!n.IsMap()) {
      issue_at(l.file, n, key, "expected a mapping, got " + yaml_describe(n));
      continue;
    }
    sub.push_back({l.file, n});
  }
  ConfigReader c(std::move(sub), path_of(key), issues_);
  std::tie(c.home_file_, c.home_line_) = absent_key_site();
  return c;
}

std::pair<std::string, int> ConfigReader::absent_key_site() const {
  if (layers_.empty()) return {home_file_, home_line_};
  return {layers_.back().file, yaml_line_of(layers_.back().node)};
}

std::vector<std::string> ConfigReader::keys() const {
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const auto& l : layers_) {
    if (!l.node.IsMap()) continue;
    for (const auto& kv : l.node)
      if (seen.insert(kv.first.Scalar()).second) out.push_back(kv.first.Scalar());
  }
  return out;
}

std::optional<std::string> ConfigReader::scalar_text(const std::string& key) {
  consumed_.insert(key);
  YAML::Node n;
  const ConfigLayer* l = top(key, &n);
  if (!l) return std::nullopt;
  if (!n.IsScalar()) {
    issue_at(l->file, n, key, "expected a scalar value, got " + yaml_describe(n));
    return std::nullopt;
  }
  return n.Scalar();
}

void ConfigReader::finish() {
  std::string known;
  for (const auto& k : consumed_) known += (known.empty() ? "" : ", ") + k;
  for (const auto& l : layers_) {
    if (!l.node.IsMap()) continue;
    for (const auto& kv : l.node) {
      const std::string k = kv.first.Scalar();
      if (consumed_.count(k)) continue;
      issue_at(l.file, kv.first, k, "unknown key (known keys here: " + (known.empty() ? "none" : known) + ")");
    }
  }
}

void ConfigReader::throw_if_issues() const {
  if (!issues_->empty()) throw ConfigError(*issues_);
}

std::function<std::string(double)> positive() {
  return [](double v) { return v > 0 ? std::string() : std::string("a number > 0"); };
}
std::function<std::string(double)> non_negative() {
  return [](double v) { return v >= 0 ? std::string() : std::string("a number >= 0"); };
}
std::function<std::string(double)> in_range(double lo, double hi) {
  return [lo, hi](double v) {
    if (v >= lo && v <= hi) return std::string();
    std::ostringstream os;
    os << "a number in [" << lo << ", " << hi << "]";
    return os.str();
  };
}
std::function<std::string(int64_t)> at_least(int64_t lo) {
  return [lo](int64_t v) { return v >= lo ? std::string() : "an integer >= " + std::to_string(lo); };
}
std::function<std::string(int64_t)> int_range(int64_t lo, int64_t hi) {
  return [lo, hi](int64_t v) {
    return (v >= lo && v <= hi) ? std::string()
                                : "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  };
}

}  // namespace mdqn::config
