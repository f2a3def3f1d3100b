#include "config/config_text.h"

#include <cstdio>

namespace mdqn::config {

std::string config_text_problem(const std::string& text, int& line) {
  line = 1;
  for (size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') ++line;
    if (c == 0) return "not a YAML text file (contains NUL bytes)";
    // Length of the UTF-8 sequence that starts here, from its lead byte (RFC 3629: at most 4 bytes,
    // no overlong 2-byte leads 0xC0/0xC1, nothing above U+10FFFF).
    const size_t n = c < 0x80 ? 1 : (c >= 0xC2 && c <= 0xDF) ? 2 : (c >= 0xE0 && c <= 0xEF) ? 3 : (c >= 0xF0 && c <= 0xF4) ? 4 : 0;
    bool ok = n > 0 && i + n <= text.size();
    for (size_t k = 1; ok && k < n; ++k) ok = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
    if (!ok) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02X", c);
      return std::string("not UTF-8 text (byte ") + hex + ")";
    }
    i += n;
  }
  return "";
}

}  // namespace mdqn::config
