#include "core/config_reader.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <tuple>

#include "core/config_text.h"
#include "core/yaml_document.h"

namespace mdqn::core {
namespace fs = std::filesystem;

namespace {

int line_of(const YAML::Node& node) {
  if (!node.IsDefined()) return 0;
  const YAML::Mark m = node.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null: return "null";
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Scalar: {
      std::string s = node.Scalar();
      if (s.size() > 60) s = s.substr(0, 57) + "...";
      return "'" + s + "'";
    }
    default: return "nothing";
  }
}

// yaml-cpp keeps the first of two equal keys silently; a typo'd duplicate must not pass unnoticed.
// Aliases are walked as often as they are used, so `budget` caps the nodes visited: nested aliases
// ("billion laughs") would otherwise take hours here (found by scripts/reliability/config_fuzz.py).
constexpr int64_t kMaxNodes = 100000;
void check_duplicates(const std::string& file, const YAML::Node& node, const std::string& path,
                      std::vector<ConfigIssue>& issues, int64_t& budget) {
  if (--budget < 0) return;
  if (node.IsMap()) {
    std::set<std::string> seen;
    for (const auto& kv : node) {
      const std::string key = kv.first.IsScalar() ? kv.first.Scalar() : std::string("<non-scalar key>");
      const std::string sub = path.empty() ? key : path + "." + key;
      if (!kv.first.IsScalar()) {
        issues.push_back({file, line_of(kv.first), path, "expected scalar keys, got a complex key"});
        continue;
      }
      if (!seen.insert(key).second) issues.push_back({file, line_of(kv.first), sub, "duplicate key"});
      check_duplicates(file, kv.second, sub, issues, budget);
      if (budget < 0) return;
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) {
      check_duplicates(file, item, path, issues, budget);
      if (budget < 0) return;
    }
  }
}

void load_recursive(const fs::path& file, std::vector<std::string>& stack, std::vector<ConfigLayer>& out,
                    std::vector<ConfigIssue>& issues) {
  const std::string name = file.string();
  for (const auto& s : stack) {
    if (fs::weakly_canonical(s) == fs::weakly_canonical(file)) {
      std::string chain;
      for (const auto& t : stack) chain += t + " -> ";
      issues.push_back({stack.back(), 0, "include", "include cycle: " + chain + name});
      return;
    }
  }
  // Only regular files of sane size: `include: /dev/zero` would otherwise read forever, and a
  // folder would read as an empty document (found by scripts/reliability/config_fuzz.py).
  std::error_code ec;
  const auto status = fs::status(file, ec);
  if (!ec && fs::exists(status) && !fs::is_regular_file(status)) {
    issues.push_back({name, 0, "", "not a regular file (a folder, device or pipe cannot be a config)"});
    return;
  }
  constexpr std::uintmax_t kMaxConfigBytes = 16u << 20;
  if (!ec && fs::exists(status) && fs::file_size(file, ec) > kMaxConfigBytes && !ec) {
    issues.push_back({name, 0, "", "file larger than 16 MiB: not a config"});
    return;
  }
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    issues.push_back({name, 0, "", "cannot open file"});
    return;
  }
  std::stringstream buf;
  buf << in.rdbuf();
  const std::string text = buf.str();
  int bad_line = 0;
  if (const std::string problem = config_text_problem(text, bad_line); !problem.empty()) {
    issues.push_back({name, bad_line, "", problem});
    return;
  }
  // One document only (YAML::Load would silently drop every document after a `---`).
  YamlDocumentResult doc = load_single_yaml_document(text);
  if (!doc.problem.empty()) {
    issues.push_back({name, doc.line, "", doc.problem});
    return;
  }
  YAML::Node root = doc.root;
  if (!root.IsMap()) {
    issues.push_back({name, line_of(root), "",
                      root.IsNull() ? std::string("expected a mapping of config sections, got an empty document")
                                    : "expected a mapping of config sections, got " + describe(root)});
    return;
  }
  const size_t before = issues.size();
  int64_t budget = kMaxNodes;
  check_duplicates(name, root, "", issues, budget);
  if (budget < 0)
    issues.push_back({name, line_of(root), "", "more than " + std::to_string(kMaxNodes) +
                                                    " YAML nodes once aliases are expanded: not a config"});
  if (issues.size() != before) return;
  stack.push_back(name);
  if (YAML::Node inc = root["include"]) {
    std::vector<YAML::Node> items;
    if (inc.IsScalar()) {
      items.push_back(inc);
    } else if (inc.IsSequence()) {
      for (const auto& i : inc) items.push_back(i);
    } else {
      issues.push_back({name, line_of(inc), "include", "expected a file name or a list of file names, got " + describe(inc)});
    }
    for (const auto& i : items) {
      if (!i.IsScalar()) {
        issues.push_back({name, line_of(i), "include", "expected a file name, got " + describe(i)});
        continue;
      }
      const fs::path target = file.parent_path() / i.Scalar();
      if (!fs::exists(target)) {
        issues.push_back({name, line_of(i), "include", "included file not found: " + target.string()});
        continue;
      }
      // Problems of the included file itself (a device, too large, broken YAML) also name the
      // line that included it, so the user finds the include as well as the file.
      const size_t first_new = issues.size();
      load_recursive(target, stack, out, issues);
      const std::string site = " (included from " + name + ":" + std::to_string(line_of(i)) + ")";
      for (size_t k = first_new; k < issues.size(); ++k)
        if (issues[k].file == target.string()) issues[k].message += site;
    }
    root.remove("include");
  }
  stack.pop_back();
  out.push_back({name, root});
}

}  // namespace

std::vector<ConfigLayer> load_config_layers(const std::string& file) {
  std::vector<ConfigLayer> layers;
  std::vector<ConfigIssue> issues;
  std::vector<std::string> stack;
  load_recursive(fs::path(file), stack, layers, issues);
  if (!issues.empty()) throw ConfigError(std::move(issues));
  return layers;
}

ConfigLayer parse_override(const std::string& assignment) {
  const auto eq = assignment.find('=');
  const std::string where = "--set " + assignment;
  if (eq == std::string::npos || eq == 0)
    throw ConfigError({{"--set", 0, "", "expected key.path=value, got '" + assignment + "'"}});
  const std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string p; std::getline(ss, p, '.');) {
    if (p.empty()) throw ConfigError({{"--set", 0, key, "empty component in key path '" + key + "'"}});
    parts.push_back(p);
  }
  YAML::Node leaf;
  try {
    leaf = value.empty() ? YAML::Node(std::string()) : YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw ConfigError({{"--set", 0, key, "invalid YAML value '" + value + "': " + e.msg}});
  }
  YAML::Node node = leaf;
  for (auto it = parts.rbegin(); it != parts.rend(); ++it) {
    YAML::Node parent(YAML::NodeType::Map);
    parent[*it] = node;
    node = parent;
  }
  return {where, node};
}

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
  int line = from_cli ? 0 : line_of(node);
  // yaml-cpp marks an empty (null) value where the NEXT token starts; name the key's line instead.
  for (const auto& l : layers_)
    if (!from_cli && node.IsNull() && l.file == file && l.node.IsMap())
      for (const auto& kv : l.node)
        if (kv.first.IsScalar() && kv.first.Scalar() == key) line = line_of(kv.first);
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
    issue_at(l->file, n, key, std::string("expected ") + expected + ", got " + describe(n));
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
    issue_at(l->file, n, key, std::string("expected ") + expected + ", got " + describe(n));
    return;
  }
  if constexpr (!std::is_same_v<T, bool>) {
    if (rule) {
      const std::string msg = rule(value);
      if (!msg.empty()) {
        issue_at(l->file, n, key, "expected " + msg + ", got " + describe(n));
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
      issue(it->file, n, std::string("expected a list of ") + what + ", got " + describe(n));
      return;
    }
    std::vector<T> values;
    for (const auto& item : n) {
      T v{};
      bool ok = item.IsScalar() && YAML::convert<T>::decode(item, v);
      if constexpr (std::is_same_v<T, double>) ok = ok && std::isfinite(v);
      if (!ok) {
        issue(it->file, item, std::string("expected a list of ") + what + ", got element " + describe(item));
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
      issue_at(l.file, n, key, "expected a mapping, got " + describe(n));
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
  return {layers_.back().file, line_of(layers_.back().node)};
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
    issue_at(l->file, n, key, "expected a scalar value, got " + describe(n));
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

}  // namespace mdqn::core
