#pragma once
// What a config error message says of a YAML node: its 1-based line, and what it is ("a list",
// "'abc'"), shared by the config loader (config_layers.cpp) and ConfigReader (config_reader.cpp).
#include <yaml-cpp/yaml.h>

#include <string>

namespace mdqn::config {

/// 1-based line of `node` in its file, 0 when unknown (an undefined node, or one made in code).
inline int yaml_line_of(const YAML::Node& node) {
  if (!node.IsDefined()) return 0;
  const YAML::Mark m = node.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

/// The node as an error message names it: its kind, or a scalar's text in quotes (cut at 60).
inline std::string yaml_describe(const YAML::Node& node) {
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

}  // namespace mdqn::config
