#include "core/run_labels.h"

#include <limits>
#include <stdexcept>

namespace mdqn::core {
namespace {

// In the order of variant_names(); table_order is the paper's order of the ablation rows.
const std::vector<Variant>& variants() {
  static const std::vector<Variant> all = {
      {kFullVariant, "Full Model", 0, {}},
      {"no_per", "No PER", 1, {"replay.sampler=uniform"}},
      {"no_encoder", "Encoder Removed", 3, {"model.encoder=dqn"}},
      {"last_state", "Last-State Buffer", 2, {"replay.storage=last_state"}},
  };
  return all;
}

std::string joined_variant_names() {
  std::string s;
  for (const std::string& n : variant_names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

// K of "constant:K" as a non-negative int64_t, or -1 when K is not decimal digits or overflows.
int64_t constant_action(const std::string& digits) {
  if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos) return -1;
  int64_t k = 0;
  for (const char c : digits) {
    const int d = c - '0';
    if (k > (std::numeric_limits<int64_t>::max() - d) / 10) return -1;
    k = k * 10 + d;
  }
  return k;
}

const std::string kConstantPrefix = "constant:";

}  // namespace

const std::vector<std::string>& variant_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Variant& v : variants()) n.push_back(v.name);
    return n;
  }();
  return names;
}

const Variant* find_variant(const std::string& name) {
  for (const Variant& v : variants())
    if (v.name == name) return &v;
  return nullptr;
}

const Variant& parse_variant(const std::string& text) {
  if (const Variant* v = find_variant(text)) return *v;
  throw std::invalid_argument("variant: expected one of " + joined_variant_names() + "; got '" + text + "'");
}

std::string BaselinePolicy::to_string() const {
  return kind == Kind::kRandom ? "random" : kConstantPrefix + std::to_string(action);
}

std::optional<BaselinePolicy> as_baseline_policy(const std::string& text) {
  if (text == "random") return BaselinePolicy{};
  if (text.compare(0, kConstantPrefix.size(), kConstantPrefix) != 0) return std::nullopt;
  const int64_t k = constant_action(text.substr(kConstantPrefix.size()));
  if (k < 0) return std::nullopt;
  return BaselinePolicy{BaselinePolicy::Kind::kConstant, k};
}

BaselinePolicy parse_baseline_policy(const std::string& text) {
  if (const std::optional<BaselinePolicy> p = as_baseline_policy(text)) return *p;
  throw std::invalid_argument("baseline policy: expected 'random' or 'constant:K'; got '" + text + "'");
}

std::string baseline_policy_problem(const std::string& text) {
  if (text.empty() || as_baseline_policy(text)) return "";
  return "'' (train), 'random' or 'constant:K'";
}

}  // namespace mdqn::core
