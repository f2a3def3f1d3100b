#include "core/run_labels.h"

#include <catch2/catch.hpp>

#include <stdexcept>
#include <string>
#include <vector>

using mdqn::core::as_baseline_policy;
using mdqn::core::baseline_policy_problem;
using mdqn::core::BaselinePolicy;
using mdqn::core::find_variant;
using mdqn::core::parse_baseline_policy;
using mdqn::core::parse_variant;
using mdqn::core::variant_names;

TEST_CASE("Run labels: the variants, their table names, order and overrides", "[core][run_labels]") {
  CHECK(variant_names() == std::vector<std::string>{"full", "no_per", "no_encoder", "last_state"});
  for (const std::string& name : variant_names()) CHECK(parse_variant(name).name == name);
  CHECK(parse_variant("full").display_name == "Full Model");
  CHECK(parse_variant("no_per").display_name == "No PER");
  CHECK(parse_variant("no_encoder").display_name == "Encoder Removed");
  CHECK(parse_variant("last_state").display_name == "Last-State Buffer");
  // The paper's tables put the last-state buffer before the encoder ablation.
  CHECK(parse_variant("full").table_order < parse_variant("no_per").table_order);
  CHECK(parse_variant("no_per").table_order < parse_variant("last_state").table_order);
  CHECK(parse_variant("last_state").table_order < parse_variant("no_encoder").table_order);
  CHECK(parse_variant("full").overrides.empty());
  CHECK(parse_variant("no_per").overrides == std::vector<std::string>{"replay.sampler=uniform"});
  CHECK(parse_variant("no_encoder").overrides == std::vector<std::string>{"model.encoder=dqn"});
  CHECK(parse_variant("last_state").overrides == std::vector<std::string>{"replay.storage=last_state"});
}

TEST_CASE("Run labels: an unknown variant names the choices and the text", "[core][run_labels]") {
  CHECK(find_variant("Full") == nullptr);
  CHECK(find_variant("") == nullptr);
  CHECK_THROWS_WITH(parse_variant("noper"),
                    "variant: expected one of full, no_per, no_encoder, last_state; got 'noper'");
  CHECK_THROWS_AS(parse_variant(""), std::invalid_argument);
}

TEST_CASE("Run labels: baseline policies round-trip through their text", "[core][run_labels]") {
  for (const std::string text : {"random", "constant:0", "constant:7", "constant:9223372036854775807"})
    CHECK(parse_baseline_policy(text).to_string() == text);
  const BaselinePolicy c = parse_baseline_policy("constant:12");
  CHECK(c.kind == BaselinePolicy::Kind::kConstant);
  CHECK(c.action == 12);
  CHECK(parse_baseline_policy("random").kind == BaselinePolicy::Kind::kRandom);
  CHECK(parse_baseline_policy(c.to_string()) == c);
}

TEST_CASE("Run labels: malformed baseline policies are refused", "[core][run_labels]") {
  for (const std::string text : {"", "Random", "constant", "constant:", "constant:-1", "constant:+1", "constant: 1",
                                 "constant:1x", "constant:9223372036854775808", "noop"}) {
    INFO(text);
    CHECK_FALSE(as_baseline_policy(text));
    CHECK_THROWS_WITH(parse_baseline_policy(text),
                      "baseline policy: expected 'random' or 'constant:K'; got '" + text + "'");
  }
}

TEST_CASE("Run labels: baseline_policy_problem accepts training and both policies", "[core][run_labels]") {
  CHECK(baseline_policy_problem("") == "");
  CHECK(baseline_policy_problem("random") == "");
  CHECK(baseline_policy_problem("constant:3") == "");
  CHECK(baseline_policy_problem("constant:x") == "'' (train), 'random' or 'constant:K'");
  CHECK(baseline_policy_problem("train") == "'' (train), 'random' or 'constant:K'");
}
