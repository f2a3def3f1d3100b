#include "util/json_text.h"

#include <catch2/catch.hpp>

#include <limits>
#include <string>

using mdqn::util::json_number;
using mdqn::util::json_string;

TEST_CASE("JSON text: strings escape quotes, backslashes and control characters", "[util][json]") {
  CHECK(json_string("") == R"("")");
  CHECK(json_string("CartPole-v1") == R"("CartPole-v1")");
  CHECK(json_string(R"(a "b" \c)") == R"("a \"b\" \\c")");
  CHECK(json_string("l1\nl2\tx\ry") == R"("l1\nl2\tx\ry")");
  CHECK(json_string(std::string("\x01\x1f\b\f", 4)) == R"("\u0001\u001f\u0008\u000c")");
  CHECK(json_string(std::string(1, '\0')) == R"("\u0000")");
  // Bytes from 0x20 up, UTF-8 and DEL included, stay as they are.
  CHECK(json_string("caf\xc3\xa9 \x7f /") == "\"caf\xc3\xa9 \x7f /\"");
}

TEST_CASE("JSON text: numbers print as an ostream does, non-finite ones as null", "[util][json]") {
  CHECK(json_number(0.5) == "0.5");
  CHECK(json_number(0.1) == "0.10000000000000001");
  CHECK(json_number(-3) == "-3");
  CHECK(json_number(1e300) == "1.0000000000000001e+300");
  CHECK(json_number(1.0 / 3.0, 10) == "0.3333333333");
  CHECK(json_number(123456789012.0, 10) == "1.23456789e+11");
  CHECK(json_number(std::numeric_limits<double>::quiet_NaN()) == "null");
  CHECK(json_number(std::numeric_limits<double>::infinity()) == "null");
  CHECK(json_number(-std::numeric_limits<double>::infinity(), 10) == "null");
}
