#pragma once
// The docs table of a config: one Markdown row per field (key, type, default, accepted, doc), from
// the same field list the decoder reads, so the reference in docs/ cannot drift from the code.
#include <sstream>
#include <string>

#include "fields/field_visitor.h"

namespace mdqn::fields {

class FieldDocs final : public FieldVisitor {
 public:
  explicit FieldDocs(std::string prefix) : prefix_(std::move(prefix)) {}

  void field(const char* key, bool& v, const char* doc) override { row(key, "bool", v ? "true" : "false", "", doc); }
  void field(const char* key, int64_t& v, IntRange range, const char* doc) override {
    row(key, "int", std::to_string(v), range.text(), doc);
  }
  void field(const char* key, double& v, RealRange range, const char* doc) override {
    row(key, "real", RealRange::fmt(v), range.text(), doc);
  }
  void text(const char* key, std::string& v, const TextRule& rule, const char* doc) override {
    row(key, "string", v, rule.accepted, doc);
  }
  void choice(const char* key, std::string& v, const std::vector<std::string>& choices, const char* doc) override {
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + ("`" + c + "`");
    row(key, "string", v, list, doc);
  }
  void list(const char* key, std::vector<int64_t>& v, IntRange each, const char* doc) override {
    std::string items;
    for (int64_t x : v) items += (items.empty() ? "" : ", ") + std::to_string(x);
    row(key, "int list", "[" + items + "]", "each " + each.text(), doc);
  }
  void list(const char* key, std::vector<double>& v, RealRange each, const char* doc) override {
    std::string items;
    for (double x : v) items += (items.empty() ? "" : ", ") + RealRange::fmt(x);
    row(key, "real list", "[" + items + "]", "each " + each.text(), doc);
  }
  void section(const char* key, const std::function<void(FieldVisitor&)>& body, const char*) override {
    FieldDocs inner(prefix_ + "." + key);
    body(inner);
    rows_ << inner.rows_.str();
  }
  void rule(const char* key, const std::string&) override { (void)key; }

  /// "| key | type | default | accepted | meaning |" rows, without the header.
  std::string rows() const { return rows_.str(); }
  static std::string header() {
    return "| key | type | default | accepted | meaning |\n| --- | --- | --- | --- | --- |\n";
  }

 private:
  void row(const char* key, const char* type, const std::string& def, const std::string& accepted, const char* doc) {
    // An empty default shows as `''`, the YAML that writes it.
    rows_ << "| `" << prefix_ << "." << key << "` | " << type << " | `" << (def.empty() ? "''" : def) << "` | " << accepted
          << " | " << doc << " |\n";
  }
  std::string prefix_;
  std::ostringstream rows_;
};

}  // namespace mdqn::fields
