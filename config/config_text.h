#pragma once
// Byte-level checks of a config file before YAML parsing: yaml-cpp accepts NUL bytes and invalid
// UTF-8 inside scalars, which would end up in run names and folder names.
#include <string>

namespace mdqn::config {

/// Empty when `text` is NUL-free, valid UTF-8; else what is wrong, with its 1-based `line`.
std::string config_text_problem(const std::string& text, int& line);

}  // namespace mdqn::config
