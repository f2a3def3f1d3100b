#pragma once
// The constructor check: runs a config's field list against its own values (no YAML), so a model
// built from a hand-made struct refuses the same values the YAML decoder refuses, with the same key.
#include <cmath>
#include <stdexcept>
#include <string>

#include "fields/field_visitor.h"

namespace mdqn::fields {

/// Collects "<prefix>.<key>: expected ..., got ..." for every field out of range.
class FieldChecker final : public FieldVisitor {
 public:
  explicit FieldChecker(std::string prefix) : prefix_(std::move(prefix)) {}

  void field(const char*, bool&, const char*) override {}
  void field(const char* key, int64_t& v, IntRange range, const char*) override {
    if (const std::string p = range.problem(v); !p.empty()) add(key, p + ", got " + std::to_string(v));
  }
  void field(const char* key, double& v, RealRange range, const char*) override {
    // Numbers must be finite, as the YAML reader requires; a range alone would pass inf at an open end.
    if (!std::isfinite(v)) return add(key, "a finite number, got " + RealRange::fmt(v));
    if (const std::string p = range.problem(v); !p.empty()) add(key, p + ", got " + RealRange::fmt(v));
  }
  void text(const char* key, std::string& v, const TextRule& rule, const char*) override {
    if (const std::string p = rule.problem(v); !p.empty()) add(key, p + ", got '" + v + "'");
  }
  void choice(const char* key, std::string& v, const std::vector<std::string>& choices, const char*) override {
    for (const auto& c : choices)
      if (c == v) return;
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + c;
    add(key, "expected one of " + list + "; got '" + v + "'", /*expected_prefix=*/false);
  }
  void list(const char* key, std::vector<int64_t>& v, IntRange each, const char*) override {
    for (int64_t x : v)
      if (const std::string p = each.problem(x); !p.empty()) add(key, "a list of " + p + " values, got " + std::to_string(x));
  }
  void list(const char* key, std::vector<double>& v, RealRange each, const char*) override {
    for (double x : v)
      if (const std::string p = std::isfinite(x) ? each.problem(x) : "a finite number"; !p.empty())
        add(key, "a list of " + p + " values, got " + RealRange::fmt(x));
  }
  void section(const char* key, const std::function<void(FieldVisitor&)>& body, const char*) override {
    FieldChecker inner(prefix_ + "." + key);
    body(inner);
    for (const auto& p : inner.problems_) problems_.push_back({std::string(key) + "." + p.key, p.message});
  }
  void rule(const char* key, const std::string& problem) override {
    if (!problem.empty()) add(key, problem, /*expected_prefix=*/false);
  }

  /// One field out of range: its key below the prefix ("mamba.d_state") and the message.
  struct Problem {
    std::string key;
    std::string message;
  };
  const std::vector<Problem>& problems() const { return problems_; }

  /// Throws std::invalid_argument listing every problem as "<prefix>.<key>: <message>", if any.
  void throw_if_problems() const {
    if (problems_.empty()) return;
    std::string msg;
    for (const auto& p : problems_) msg += (msg.empty() ? "" : "; ") + prefix_ + "." + p.key + ": " + p.message;
    throw std::invalid_argument(msg);
  }

 private:
  void add(const char* key, const std::string& what, bool expected_prefix = true) {
    problems_.push_back({key, (expected_prefix ? "expected " : "") + what});
  }
  std::string prefix_;
  std::vector<Problem> problems_;
};

/// The problems of `config` against its field list, with keys relative to the config.
template <class Config, class... Context>
std::vector<FieldChecker::Problem> field_problems(const Config& config, const Context&... context) {
  Config copy = config;
  FieldChecker checker("");
  copy.visit(checker, context...);
  return checker.problems();
}

/// Checks `config` (anything with `void visit(FieldVisitor&, context...)`) against its field list;
/// throws std::invalid_argument naming `<prefix>.<key>` for every value out of range.
template <class Config, class... Context>
void check_fields(const Config& config, const std::string& prefix, const Context&... context) {
  Config copy = config;  // visitors take fields by reference; the check never writes
  FieldChecker checker(prefix);
  copy.visit(checker, context...);
  checker.throw_if_problems();
}

}  // namespace mdqn::fields
