#pragma once
// The labels a run carries besides its model: the ablation variant (full, no_per, no_encoder,
// last_state) and the fixed baseline policy ("random", "constant:K"). Each is defined here once, with
// everything the config reader, the sweep and the result tables need to know about it.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace mdqn::core {

/// One ablation variant: how configs and run names spell it, how the paper's tables show it, where
/// it sits in their order, and the config overrides that select it (config, never code forks).
struct Variant {
  std::string name;                    ///< "no_per"
  std::string display_name;            ///< "No PER"
  int table_order = 0;                 ///< full, no_per, last_state, no_encoder
  std::vector<std::string> overrides;  ///< {"replay.sampler=uniform"}
};

/// The variant a run is unless it names another: the model as the paper describes it.
inline constexpr const char* kFullVariant = "full";

/// The variant names in the order full, no_per, no_encoder, last_state.
const std::vector<std::string>& variant_names();

/// The variant named `name`, or nullptr when there is none.
const Variant* find_variant(const std::string& name);

/// The variant named `text`; throws std::invalid_argument "variant: expected one of full, no_per,
/// no_encoder, last_state; got '<text>'".
const Variant& parse_variant(const std::string& text);

/// A fixed policy that never learns: uniform random actions, or always action K.
struct BaselinePolicy {
  enum class Kind { kRandom, kConstant };
  Kind kind = Kind::kRandom;
  int64_t action = 0;  ///< the action of a kConstant policy

  std::string to_string() const;  ///< "random" or "constant:K"
  bool operator==(const BaselinePolicy& o) const { return kind == o.kind && action == o.action; }
};

/// "random" or "constant:K" (K decimal digits that fit int64_t) as a policy; nullopt for anything else.
std::optional<BaselinePolicy> as_baseline_policy(const std::string& text);

/// As as_baseline_policy, but throws std::invalid_argument "baseline policy: expected 'random' or
/// 'constant:K'; got '<text>'" for anything else.
BaselinePolicy parse_baseline_policy(const std::string& text);

/// What is wrong with run.baseline_policy = `text`: "" when it is "" (train), "random" or
/// "constant:K", else the phrase "'' (train), 'random' or 'constant:K'".
std::string baseline_policy_problem(const std::string& text);

}  // namespace mdqn::core
