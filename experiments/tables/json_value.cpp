#include "experiments/tables/json_value.h"

#include <charconv>
#include <fstream>
#include <sstream>

namespace mdqn::experiments {

JsonValue JsonValue::boolean(bool b) {
  JsonValue v;
  v.type_ = Type::kBool;
  v.bool_ = b;
  return v;
}
JsonValue JsonValue::number(double x) {
  JsonValue v;
  v.type_ = Type::kNumber;
  v.number_ = x;
  return v;
}
JsonValue JsonValue::string(std::string s) {
  JsonValue v;
  v.type_ = Type::kString;
  v.string_ = std::move(s);
  return v;
}
JsonValue JsonValue::array(Array a) {
  JsonValue v;
  v.type_ = Type::kArray;
  v.array_ = std::make_shared<const Array>(std::move(a));
  return v;
}
JsonValue JsonValue::object(Object o) {
  JsonValue v;
  v.type_ = Type::kObject;
  v.object_ = std::make_shared<const Object>(std::move(o));
  return v;
}

const char* type_name(JsonValue::Type type) {
  switch (type) {
    case JsonValue::Type::kNull: return "null";
    case JsonValue::Type::kBool: return "boolean";
    case JsonValue::Type::kNumber: return "number";
    case JsonValue::Type::kString: return "string";
    case JsonValue::Type::kArray: return "array";
    case JsonValue::Type::kObject: return "object";
  }
  return "?";
}

namespace {
[[noreturn]] void wrong_type(JsonValue::Type want, JsonValue::Type got) {
  throw std::logic_error(std::string("JSON value: expected ") + type_name(want) + ", got " + type_name(got));
}
}  // namespace

bool JsonValue::as_bool() const {
  if (type_ != Type::kBool) wrong_type(Type::kBool, type_);
  return bool_;
}
double JsonValue::as_number() const {
  if (type_ != Type::kNumber) wrong_type(Type::kNumber, type_);
  return number_;
}
const std::string& JsonValue::as_string() const {
  if (type_ != Type::kString) wrong_type(Type::kString, type_);
  return string_;
}
const JsonValue::Array& JsonValue::as_array() const {
  if (type_ != Type::kArray) wrong_type(Type::kArray, type_);
  return *array_;
}
const JsonValue::Object& JsonValue::as_object() const {
  if (type_ != Type::kObject) wrong_type(Type::kObject, type_);
  return *object_;
}
const JsonValue* JsonValue::find(const std::string& key) const {
  if (type_ != Type::kObject) return nullptr;
  for (const auto& [k, v] : *object_) {
    if (k == key) return &v;
  }
  return nullptr;
}

namespace {

// Recursive descent over the text; depth is bounded so a hostile file cannot overflow the stack.
class Parser {
 public:
  Parser(const std::string& text, const std::string& source) : text_(text), source_(source) {}

  JsonValue document() {
    skip_ws();
    JsonValue v = value(0);
    skip_ws();
    if (pos_ != text_.size()) fail("end of document", describe_here());
    return v;
  }

 private:
  static constexpr int kMaxDepth = 256;

  [[noreturn]] void fail(const std::string& expected, const std::string& got) const {
    int line = 1;
    int col = 1;
    for (std::size_t i = 0; i < pos_ && i < text_.size(); ++i) {
      if (text_[i] == '\n') {
        ++line;
        col = 1;
      } else {
        ++col;
      }
    }
    throw JsonError(source_ + ":" + std::to_string(line) + ":" + std::to_string(col) + ": expected " + expected + ", got " + got);
  }

  std::string describe_here() const {
    if (pos_ >= text_.size()) return "end of file";
    const auto c = static_cast<unsigned char>(text_[pos_]);
    if (c < 0x20) return "control character " + std::to_string(c);
    return "'" + text_.substr(pos_, 12) + (pos_ + 12 < text_.size() ? "...'" : "'");
  }

  void skip_ws() {
    while (pos_ < text_.size() &&
           (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' || text_[pos_] == '\r')) {
      ++pos_;
    }
  }

  bool consume_literal(const char* lit) {
    const std::string s(lit);
    if (text_.compare(pos_, s.size(), s) == 0) {
      pos_ += s.size();
      return true;
    }
    return false;
  }

  JsonValue value(int depth) {
    if (depth > kMaxDepth) fail("nesting depth <= " + std::to_string(kMaxDepth), "deeper nesting");
    if (pos_ >= text_.size()) fail("a JSON value", "end of file");
    const char c = text_[pos_];
    if (c == '{') return object(depth);
    if (c == '[') return array(depth);
    if (c == '"') return JsonValue::string(string());
    if (c == '-' || (c >= '0' && c <= '9')) return number();
    if (consume_literal("true")) return JsonValue::boolean(true);
    if (consume_literal("false")) return JsonValue::boolean(false);
    if (consume_literal("null")) return JsonValue();
    if (text_.compare(pos_, 3, "NaN") == 0 || text_.compare(pos_, 8, "Infinity") == 0 ||
        text_.compare(pos_, 9, "-Infinity") == 0) {
      fail("a JSON value (NaN and Infinity are not valid JSON)", describe_here());
    }
    fail("a JSON value", describe_here());
  }

  JsonValue object(int depth) {
    ++pos_;  // '{'
    JsonValue::Object members;
    skip_ws();
    if (pos_ < text_.size() && text_[pos_] == '}') {
      ++pos_;
      return JsonValue::object(std::move(members));
    }
    while (true) {
      skip_ws();
      if (pos_ >= text_.size() || text_[pos_] != '"') fail("a string key", describe_here());
      const std::size_t key_pos = pos_;
      std::string key = string();
      for (const auto& m : members) {
        if (m.first == key) {
          pos_ = key_pos;
          fail("unique keys", "a second '" + key + "'");
        }
      }
      skip_ws();
      if (pos_ >= text_.size() || text_[pos_] != ':') fail("':'", describe_here());
      ++pos_;
      skip_ws();
      members.emplace_back(std::move(key), value(depth + 1));
      skip_ws();
      if (pos_ < text_.size() && text_[pos_] == ',') {
        ++pos_;
        continue;
      }
      if (pos_ < text_.size() && text_[pos_] == '}') {
        ++pos_;
        return JsonValue::object(std::move(members));
      }
      fail("',' or '}'", describe_here());
    }
  }

  JsonValue array(int depth) {
    ++pos_;  // '['
    JsonValue::Array items;
    skip_ws();
    if (pos_ < text_.size() && text_[pos_] == ']') {
      ++pos_;
      return JsonValue::array(std::move(items));
    }
    while (true) {
      skip_ws();
      items.push_back(value(depth + 1));
      skip_ws();
      if (pos_ < text_.size() && text_[pos_] == ',') {
        ++pos_;
        continue;
      }
      if (pos_ < text_.size() && text_[pos_] == ']') {
        ++pos_;
        return JsonValue::array(std::move(items));
      }
      fail("',' or ']'", describe_here());
    }
  }

  JsonValue number() {
    const std::size_t start = pos_;
    auto digits = [&] {
      const std::size_t d0 = pos_;
      while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') ++pos_;
      return pos_ - d0;
    };
    if (text_[pos_] == '-') ++pos_;
    if (pos_ < text_.size() && text_[pos_] == '0') {
      ++pos_;
    } else if (digits() == 0) {
      fail("a digit", describe_here());
    }
    if (pos_ < text_.size() && text_[pos_] == '.') {
      ++pos_;
      if (digits() == 0) fail("a digit after '.'", describe_here());
    }
    if (pos_ < text_.size() && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
      ++pos_;
      if (pos_ < text_.size() && (text_[pos_] == '+' || text_[pos_] == '-')) ++pos_;
      if (digits() == 0) fail("a digit in the exponent", describe_here());
    }
    const std::string token = text_.substr(start, pos_ - start);
    // from_chars is locale-independent (strtod would read "0,5" under a German locale).
    double x = 0;
    const auto res = std::from_chars(token.data(), token.data() + token.size(), x);
    if (res.ec == std::errc::result_out_of_range) {
      // Underflow to 0 is harmless for scores; overflow is not.
      if (token.find("e-") != std::string::npos || token.find("E-") != std::string::npos) {
        return JsonValue::number(0.0);
      }
      pos_ = start;
      fail("a number within double range", "'" + token + "'");
    }
    return JsonValue::number(x);
  }

  unsigned hex4() {
    if (pos_ + 4 > text_.size()) fail("4 hex digits after \\u", describe_here());
    unsigned v = 0;
    for (int i = 0; i < 4; ++i) {
      const char c = text_[pos_++];
      v <<= 4;
      if (c >= '0' && c <= '9') v |= static_cast<unsigned>(c - '0');
      else if (c >= 'a' && c <= 'f') v |= static_cast<unsigned>(c - 'a' + 10);
      else if (c >= 'A' && c <= 'F') v |= static_cast<unsigned>(c - 'A' + 10);
      else {
        --pos_;
        fail("a hex digit", describe_here());
      }
    }
    return v;
  }

  static void append_utf8(std::string& out, unsigned cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }

  std::string string() {
    ++pos_;  // opening quote
    std::string out;
    while (true) {
      if (pos_ >= text_.size()) fail("a closing '\"'", "end of file");
      const char c = text_[pos_];
      if (c == '"') {
        ++pos_;
        return out;
      }
      if (static_cast<unsigned char>(c) < 0x20) fail("an escaped control character inside a string", describe_here());
      if (c != '\\') {
        out += c;
        ++pos_;
        continue;
      }
      ++pos_;
      if (pos_ >= text_.size()) fail("an escape character", "end of file");
      const char e = text_[pos_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          unsigned cp = hex4();
          if (cp >= 0xD800 && cp <= 0xDBFF) {
            if (!consume_literal("\\u")) fail("a low surrogate \\uDC00-\\uDFFF", describe_here());
            const unsigned lo = hex4();
            if (lo < 0xDC00 || lo > 0xDFFF) fail("a low surrogate \\uDC00-\\uDFFF", "\\u" + std::to_string(lo));
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
            fail("a high surrogate before a low one", "a lone low surrogate");
          }
          append_utf8(out, cp);
          break;
        }
        default:
          --pos_;
          fail("a valid escape (\\\" \\\\ \\/ \\b \\f \\n \\r \\t \\uXXXX)", describe_here());
      }
    }
  }

  const std::string& text_;
  const std::string& source_;
  std::size_t pos_ = 0;
};

}  // namespace

JsonValue parse_json(const std::string& text, const std::string& source) { return Parser(text, source).document(); }

JsonValue read_json_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw JsonError(path + ": cannot open file (missing or unreadable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_json(ss.str(), path);
}

}  // namespace mdqn::experiments
