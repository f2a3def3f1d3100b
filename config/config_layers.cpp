// Loading a config file into layers (includes resolved depth-first, each file checked for what
// yaml-cpp would let pass silently: duplicate keys, extra documents, alias bombs, devices) and
// turning a `--set key.path=value` into a one-key layer. ConfigReader (config_reader.cpp) reads them.
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "config/config_reader.h"
#include "config/config_text.h"
#include "config/yaml_document.h"
#include "config/yaml_node_info.h"

namespace mdqn::config {
namespace fs = std::filesystem;

namespace {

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
        issues.push_back({file, yaml_line_of(kv.first), path, "expected scalar keys, got a complex key"});
        continue;
      }
      if (!seen.insert(key).second) issues.push_back({file, yaml_line_of(kv.first), sub, "duplicate key"});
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
    issues.push_back({name, yaml_line_of(root), "",
                      root.IsNull() ? std::string("expected a mapping of config sections, got an empty document")
                                    : "expected a mapping of config sections, got " + yaml_describe(root)});
    return;
  }
  const size_t before = issues.size();
  int64_t budget = kMaxNodes;
  check_duplicates(name, root, "", issues, budget);
  if (budget < 0)
    issues.push_back({name, yaml_line_of(root), "", "more than " + std::to_string(kMaxNodes) +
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
      issues.push_back({name, yaml_line_of(inc), "include", "expected a file name or a list of file names, got " + yaml_describe(inc)});
    }
    for (const auto& i : items) {
      if (!i.IsScalar()) {
        issues.push_back({name, yaml_line_of(i), "include", "expected a file name, got " + yaml_describe(i)});
        continue;
      }
      const fs::path target = file.parent_path() / i.Scalar();
      if (!fs::exists(target)) {
        issues.push_back({name, yaml_line_of(i), "include", "included file not found: " + target.string()});
        continue;
      }
      // Problems of the included file itself (a device, too large, broken YAML) also name the
      // line that included it, so the user finds the include as well as the file.
      const size_t first_new = issues.size();
      load_recursive(target, stack, out, issues);
      const std::string site = " (included from " + name + ":" + std::to_string(yaml_line_of(i)) + ")";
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

}  // namespace mdqn::config
