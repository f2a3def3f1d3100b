#pragma once
// Parses a config text that must hold exactly one YAML document, without yaml-cpp's LoadAll:
// yaml-cpp 0.7's LoadAll never returns when a document starts with a stray ',' (its parser reports
// an empty document without consuming the token, so LoadAll appends empty documents forever; a
// two-byte file ",#" hung `mdqn config check`, found by the libFuzzer harness tests/fuzz/config_fuzz.cpp).
#include <yaml-cpp/yaml.h>

#include <string>

namespace mdqn::config {

struct YamlDocumentResult {
  YAML::Node root;      ///< the document (Null for an empty text) when `problem` is empty
  std::string problem;  ///< what is wrong, empty when the text is one well-formed document
  int line = 0;         ///< 1-based line of the problem, 0 when unknown
};

/// One document of `text`: several documents (`---`), broken YAML and tokens the parser cannot
/// get past are problems with their line. Never loops forever.
YamlDocumentResult load_single_yaml_document(const std::string& text);

}  // namespace mdqn::config
