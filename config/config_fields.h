#pragma once
// The YAML side of the field lists (fields/field_visitor.h): one visitor decodes a config struct
// from a ConfigReader, another emits it, both walking the struct's own `visit` list.
#include <yaml-cpp/yaml.h>

#include "config/config_reader.h"
#include "fields/field_visitor.h"

namespace mdqn::config {

/// Reads each visited field from `reader` (absent keys keep their defaults) with the field's range;
/// sections read a child mapping and report its unknown keys. The caller finishes `reader` itself.
class FieldReader final : public fields::FieldVisitor {
 public:
  explicit FieldReader(ConfigReader& reader) : r_(reader) {}
  void field(const char* key, bool& v, const char* doc) override;
  void field(const char* key, int64_t& v, fields::IntRange range, const char* doc) override;
  void field(const char* key, double& v, fields::RealRange range, const char* doc) override;
  void text(const char* key, std::string& v, const fields::TextRule& rule, const char* doc) override;
  void choice(const char* key, std::string& v, const std::vector<std::string>& choices, const char* doc) override;
  void list(const char* key, std::vector<int64_t>& v, fields::IntRange each, const char* doc) override;
  void list(const char* key, std::vector<double>& v, fields::RealRange each, const char* doc) override;
  void section(const char* key, const std::function<void(FieldVisitor&)>& body, const char* doc) override;
  void rule(const char* key, const std::string& problem) override;

 private:
  ConfigReader& r_;
};

/// Writes each visited field as a key of the current YAML mapping (lists in flow style), sections
/// as nested mappings. The caller opens and closes the enclosing mapping.
class FieldEmitter final : public fields::FieldVisitor {
 public:
  explicit FieldEmitter(YAML::Emitter& out) : out_(out) {}
  void field(const char* key, bool& v, const char* doc) override;
  void field(const char* key, int64_t& v, fields::IntRange range, const char* doc) override;
  void field(const char* key, double& v, fields::RealRange range, const char* doc) override;
  void text(const char* key, std::string& v, const fields::TextRule& rule, const char* doc) override;
  void choice(const char* key, std::string& v, const std::vector<std::string>& choices, const char* doc) override;
  void list(const char* key, std::vector<int64_t>& v, fields::IntRange each, const char* doc) override;
  void list(const char* key, std::vector<double>& v, fields::RealRange each, const char* doc) override;
  void section(const char* key, const std::function<void(FieldVisitor&)>& body, const char* doc) override;
  void rule(const char*, const std::string&) override {}

 private:
  YAML::Emitter& out_;
};

/// Decodes `config` (anything with `void visit(fields::FieldVisitor&)`) from `reader`.
template <class Config>
void decode_fields(ConfigReader& reader, Config& config) {
  FieldReader visitor(reader);
  config.visit(visitor);
}

/// Emits `config` as one YAML mapping.
template <class Config>
void emit_fields(YAML::Emitter& out, const Config& config) {
  Config copy = config;  // visitors take fields by reference; emitting never writes
  FieldEmitter visitor(out);
  out << YAML::BeginMap;
  copy.visit(visitor);
  out << YAML::EndMap;
}

}  // namespace mdqn::config
