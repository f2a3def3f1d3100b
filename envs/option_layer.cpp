#include "envs/option_layer.h"

#include "config/yaml_document.h"

namespace mdqn::envs {

namespace {

// "20,30", "20 30" and "[20, 30]" all as the flow list "[20, 30]": scripts and --option pass
// number lists in all three forms.
std::string as_flow_list(const std::string& text) {
  const auto first = text.find_first_not_of(" \t");
  if (first != std::string::npos && text[first] == '[') return text;
  std::string items;
  std::string item;
  const auto flush = [&] {
    if (item.empty()) return;
    items += (items.empty() ? "" : ", ") + item;
    item.clear();
  };
  for (char c : text) {
    if (c == ',' || c == ' ' || c == '\t') flush();
    else item += c;
  }
  flush();
  return "[" + items + "]";
}

YAML::Node option_node(const std::string& text) {
  if (text.empty()) return YAML::Node(std::string());  // as `--set key=` gives it
  const config::YamlDocumentResult doc = config::load_single_yaml_document(text);
  // Text that is not one YAML scalar or list (broken YAML, a mapping) stays the text itself, so
  // the reader's message quotes what was given.
  if (!doc.problem.empty() || doc.root.IsMap() || !doc.root.IsDefined()) return YAML::Node(text);
  return doc.root;
}

}  // namespace

config::ConfigLayer options_layer(const std::string& env_id, const EnvOptions& options,
                                  const std::set<std::string>& number_lists) {
  YAML::Node map(YAML::NodeType::Map);
  for (const auto& [key, text] : options) map[key] = option_node(number_lists.count(key) ? as_flow_list(text) : text);
  return {env_id + " options", map};
}

void finish_options(const std::string& env_id, const EnvOptions& options, config::ConfigReader& reader) {
  reader.finish();
  std::vector<OptionIssue> issues;
  for (const config::ConfigIssue& issue : reader.issues()) {
    std::string message = issue.message;
    // The reader names a list, mapping or null by its kind; name the option's text as well.
    const auto it = options.find(issue.path);
    for (const char* kind : {", got a list", ", got a mapping", ", got null"}) {
      const std::string k(kind);
      if (it != options.end() && message.size() >= k.size() &&
          message.compare(message.size() - k.size(), k.size(), k) == 0)
        message += " '" + it->second + "'";
    }
    issues.push_back({issue.path, message});
  }
  if (!issues.empty()) throw EnvOptionError(env_id, std::move(issues));
}

}  // namespace mdqn::envs
