#pragma once
// The pieces every hand-written JSON file of mdqn is made of (summary.json, plan.json, policy
// metadata, bench reports): string literals and numbers, spelled one way. Header-only and free of
// dependencies so that models/, core/ and experiments/ can all use it.
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>
#include <string>

namespace mdqn::util {

/// `s` as a JSON string literal, quotes included: '"' and '\' escaped, newline, tab and carriage
/// return as \n \t \r, every other control character as \u00xx; bytes >= 0x20 (UTF-8 included) as
/// they are.
inline std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (const unsigned char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += static_cast<char>(c);
    } else if (c == '\n') {
      o += "\\n";
    } else if (c == '\t') {
      o += "\\t";
    } else if (c == '\r') {
      o += "\\r";
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      o += buf;
    } else {
      o += static_cast<char>(c);
    }
  }
  return o + "\"";
}

/// `v` with `digits` significant digits as an ostream prints it (17, the default, reads back as
/// the same double); null for NaN and infinities, which JSON cannot spell.
inline std::string json_number(double v, int digits = 17) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream os;
  os << std::setprecision(digits) << v;
  return os.str();
}

}  // namespace mdqn::util
