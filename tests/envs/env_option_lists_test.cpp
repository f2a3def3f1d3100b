// Every registered env's option list (what `mdqn config fields env` prints) is what its option
// reader accepts, with the defaults it prints, and the constructor check refuses what the reader
// refuses (envs/registry.h, envs/option_layer.h).
#include <catch2/catch.hpp>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "envs/cartpole/cartpole.h"
#include "envs/lunar_lander/lunar_lander.h"
#include "envs/registry.h"

namespace {
// Each visited option as (key, its default written as an option text).
class DefaultTexts final : public mdqn::fields::FieldVisitor {
 public:
  std::vector<std::pair<std::string, std::string>> options;
  void field(const char* key, bool& v, const char*) override { options.emplace_back(key, v ? "true" : "false"); }
  void field(const char* key, int64_t& v, mdqn::fields::IntRange, const char*) override {
    options.emplace_back(key, std::to_string(v));
  }
  void field(const char* key, double& v, mdqn::fields::RealRange, const char*) override { options.emplace_back(key, text(v)); }
  void text(const char* key, std::string& v, const mdqn::fields::TextRule&, const char*) override { options.emplace_back(key, v); }
  void choice(const char* key, std::string& v, const std::vector<std::string>&, const char*) override {
    options.emplace_back(key, v);
  }
  void list(const char* key, std::vector<int64_t>& v, mdqn::fields::IntRange, const char*) override {
    std::string s;
    for (int64_t x : v) s += (s.empty() ? "" : ", ") + std::to_string(x);
    options.emplace_back(key, "[" + s + "]");
  }
  void list(const char* key, std::vector<double>& v, mdqn::fields::RealRange, const char*) override {
    std::string s;
    for (double x : v) s += (s.empty() ? "" : ", ") + text(x);
    options.emplace_back(key, "[" + s + "]");
  }
  void section(const char*, const std::function<void(FieldVisitor&)>&, const char*) override {}
  void rule(const char*, const std::string&) override {}

 private:
  static std::string text(double x) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", x);
    return buf;
  }
};
}  // namespace

TEST_CASE("Env option lists: each listed option and its default are accepted by the env", "[envs][options]") {
  for (const std::string& id : mdqn::envs::registered_ids()) {
    DefaultTexts defaults;
    mdqn::envs::visit_default_options(id, defaults);
    CAPTURE(id);
    CHECK_FALSE(defaults.options.empty());
    mdqn::envs::EnvOptions all;
    for (const auto& [key, value] : defaults.options) all[key] = value;
    CHECK_NOTHROW(mdqn::envs::make(id, all));  // every key known, every default in its own range
  }
  CHECK_THROWS_WITH(mdqn::envs::visit_default_options("Nope-v0", *std::make_unique<DefaultTexts>()),
                    Catch::Contains("unknown env id 'Nope-v0'"));
}

TEST_CASE("Env option lists: the constructor refuses what the reader refuses, by key", "[envs][options]") {
  mdqn::envs::CartPoleOptions c;
  c.reset_low = 0.1;
  c.reset_high = 0.0;
  try {
    mdqn::envs::CartPole env(c);
    FAIL("expected EnvOptionError");
  } catch (const mdqn::envs::EnvOptionError& e) {
    REQUIRE(e.issues().size() == 1);
    CHECK(e.issues()[0].key == "reset_high");
    CHECK(e.issues()[0].message == "expected a number >= reset_low (0.1), got 0");
  }
  // gravity's interval is open at both ends, in the reader as in the constructor.
  CHECK_THROWS_WITH(mdqn::envs::make("LunarLander-v3", {{"gravity", "-12"}}),
                    Catch::Contains("gravity") && Catch::Contains("(-12, 0)"));
  mdqn::envs::LunarLanderOptions l;
  l.gravity = 0.0;
  CHECK_THROWS_WITH(mdqn::envs::LunarLander(l), Catch::Contains("gravity: expected a number in (-12, 0), got 0"));
}
