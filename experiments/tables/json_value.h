#pragma once
// A small strict JSON reader (RFC 8259) for summary.json files: no comments, no trailing commas,
// no NaN/Infinity, no duplicate keys. Errors name the source and the line:column.
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace mdqn::experiments {

/// Thrown for malformed JSON: "<source>:<line>:<column>: <what was expected>, got <what>".
class JsonError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One parsed JSON value. Objects keep their keys in file order.
class JsonValue {
 public:
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };
  using Array = std::vector<JsonValue>;
  using Object = std::vector<std::pair<std::string, JsonValue>>;

  JsonValue() = default;
  static JsonValue boolean(bool b);
  static JsonValue number(double x);
  static JsonValue string(std::string s);
  static JsonValue array(Array a);
  static JsonValue object(Object o);

  Type type() const { return type_; }
  bool is_null() const { return type_ == Type::kNull; }
  bool is_bool() const { return type_ == Type::kBool; }
  bool is_number() const { return type_ == Type::kNumber; }
  bool is_string() const { return type_ == Type::kString; }
  bool is_array() const { return type_ == Type::kArray; }
  bool is_object() const { return type_ == Type::kObject; }

  /// Typed access; each throws std::logic_error when the value has another type.
  bool as_bool() const;
  double as_number() const;
  const std::string& as_string() const;
  const Array& as_array() const;
  const Object& as_object() const;

  /// The member `key` of an object, or nullptr when absent (or when this is not an object).
  const JsonValue* find(const std::string& key) const;

 private:
  Type type_ = Type::kNull;
  bool bool_ = false;
  double number_ = 0;
  std::string string_;
  std::shared_ptr<const Array> array_;
  std::shared_ptr<const Object> object_;
};

/// "null", "boolean", "number", "string", "array", "object".
const char* type_name(JsonValue::Type type);

/// Parses one JSON document; `source` (a file name) prefixes every error message.
JsonValue parse_json(const std::string& text, const std::string& source);

/// Reads and parses a file; a missing or unreadable file throws JsonError naming it.
JsonValue read_json_file(const std::string& path);

}  // namespace mdqn::experiments
