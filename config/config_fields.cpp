// FieldReader and FieldEmitter: the ConfigReader and yaml-cpp ends of the config field lists.
#include "config/config_fields.h"

namespace mdqn::config {

void FieldReader::field(const char* key, bool& v, const char*) { r_.read(key, v); }

void FieldReader::field(const char* key, int64_t& v, fields::IntRange range, const char*) {
  r_.read(key, v, [range](int64_t x) { return range.problem(x); });
}

void FieldReader::field(const char* key, double& v, fields::RealRange range, const char*) {
  r_.read(key, v, [range](double x) { return range.problem(x); });
}

void FieldReader::text(const char* key, std::string& v, const fields::TextRule& rule, const char*) {
  r_.read(key, v, rule.problem);
}

void FieldReader::choice(const char* key, std::string& v, const std::vector<std::string>& choices, const char*) {
  r_.read_choice(key, v, choices);
}

void FieldReader::list(const char* key, std::vector<int64_t>& v, fields::IntRange each, const char*) {
  r_.read(key, v);
  for (int64_t x : v)
    if (const std::string p = each.problem(x); !p.empty()) {
      r_.add_issue(key, "expected a list of values each " + each.text() + ", got " + std::to_string(x));
      break;
    }
}

void FieldReader::list(const char* key, std::vector<double>& v, fields::RealRange each, const char*) {
  r_.read(key, v);
  for (double x : v)
    if (const std::string p = each.problem(x); !p.empty()) {
      r_.add_issue(key, "expected a list of values each " + each.text() + ", got " + fields::RealRange::fmt(x));
      break;
    }
}

void FieldReader::section(const char* key, const std::function<void(FieldVisitor&)>& body, const char*) {
  ConfigReader child = r_.child(key);
  FieldReader inner(child);
  body(inner);
  child.finish();
}

void FieldReader::rule(const char* key, const std::string& problem) {
  if (!problem.empty()) r_.add_issue(key, problem);
}

void FieldEmitter::field(const char* key, bool& v, const char*) { out_ << YAML::Key << key << YAML::Value << v; }

void FieldEmitter::field(const char* key, int64_t& v, fields::IntRange, const char*) {
  out_ << YAML::Key << key << YAML::Value << v;
}

void FieldEmitter::field(const char* key, double& v, fields::RealRange, const char*) {
  out_ << YAML::Key << key << YAML::Value << v;
}

void FieldEmitter::text(const char* key, std::string& v, const fields::TextRule&, const char*) {
  out_ << YAML::Key << key << YAML::Value << v;
}

void FieldEmitter::choice(const char* key, std::string& v, const std::vector<std::string>&, const char*) {
  out_ << YAML::Key << key << YAML::Value << v;
}

void FieldEmitter::list(const char* key, std::vector<int64_t>& v, fields::IntRange, const char*) {
  out_ << YAML::Key << key << YAML::Value << YAML::Flow << v;
}

void FieldEmitter::list(const char* key, std::vector<double>& v, fields::RealRange, const char*) {
  out_ << YAML::Key << key << YAML::Value << YAML::Flow << v;
}

void FieldEmitter::section(const char* key, const std::function<void(FieldVisitor&)>& body, const char*) {
  out_ << YAML::Key << key << YAML::Value << YAML::BeginMap;
  body(*this);
  out_ << YAML::EndMap;
}

}  // namespace mdqn::config
