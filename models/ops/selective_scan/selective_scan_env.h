#pragma once
// The CUDA scan's word-valued override variables (MDQN_SCAN_FWD, MDQN_SCAN_RW_POLY,
// MDQN_SCAN_BWD_DECAY), read the same way: unset or empty keeps the default, one of the listed words
// picks it, anything else is an error naming the variable, the words and the value (never a silent
// fall back to the default). Host code only; the launchers read them per call.
#include <cstdlib>
#include <initializer_list>
#include <stdexcept>
#include <string>

namespace mdqn::ops::cuda {

// -1 when `name` is unset or empty, else the index of its value in `words`.
inline int env_choice(const char* name, std::initializer_list<const char*> words) {
  const char* v = std::getenv(name);
  if (!v || !*v) return -1;
  int i = 0;
  for (const char* w : words) {
    if (std::string(v) == w) return i;
    ++i;
  }
  std::string expected;
  i = 0;
  for (const char* w : words) {
    expected += (i == 0 ? "" : i + 1 == static_cast<int>(words.size()) ? " or " : ", ") + std::string(w);
    ++i;
  }
  throw std::runtime_error(std::string(name) + ": expected " + expected + ", got '" + v + "'");
}

}  // namespace mdqn::ops::cuda
