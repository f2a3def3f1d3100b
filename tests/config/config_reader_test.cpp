#include "config/config_reader.h"

#include <catch2/catch.hpp>

#include "tests/support/temp_dir.h"

using mdqn::config::ConfigError;
using mdqn::config::ConfigReader;
using mdqn::config::load_config_layers;
using mdqn::config::parse_override;

namespace {
// Runs `body` and returns the ConfigError's message ("" if nothing was thrown).
template <class F>
std::string error_of(F&& body) {
  try {
    body();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("ConfigReader: typed reads keep defaults for absent keys", "[config]") {
  mdqn::testing::TempDir dir;
  const auto f = dir.write("a.yaml", "sec:\n  lr: 0.001\n  steps: 2e4\n  name: abc\n  flag: true\n  list: [1, 2.5]\n");
  ConfigReader root(load_config_layers(f));
  ConfigReader r = root.child("sec");
  double lr = 0.5, absent = 7.0;
  int64_t steps = 0;
  std::string name;
  bool flag = false;
  std::vector<double> list;
  r.read("lr", lr);
  r.read("absent", absent);
  r.read("steps", steps);
  r.read("name", name);
  r.read("flag", flag);
  r.read("list", list);
  r.finish();
  root.finish();
  REQUIRE_NOTHROW(root.throw_if_issues());
  CHECK(lr == 0.001);
  CHECK(absent == 7.0);
  CHECK(steps == 20000);
  CHECK(name == "abc");
  CHECK(flag);
  CHECK(list == std::vector<double>{1.0, 2.5});
}

TEST_CASE("ConfigReader: every mistake is reported at once with file:line", "[config]") {
  mdqn::testing::TempDir dir;
  const auto f = dir.write("bad.yaml", "sec:\n  lr: fast\n  steps: 1.5\n  typo_key: 3\n  flag: maybe\n");
  ConfigReader root(load_config_layers(f));
  ConfigReader r = root.child("sec");
  double lr = 0;
  int64_t steps = 0;
  bool flag = false;
  r.read("lr", lr, mdqn::config::positive());
  r.read("steps", steps, mdqn::config::at_least(1));
  r.read("flag", flag);
  r.finish();
  root.finish();
  const std::string msg = error_of([&] { root.throw_if_issues(); });
  CHECK(msg == f + ":2: sec.lr: expected a finite number, got 'fast'\n" +
                   f + ":3: sec.steps: expected an integer, got '1.5'\n" +
                   f + ":5: sec.flag: expected true or false, got 'maybe'\n" +
                   f + ":4: sec.typo_key: unknown key (known keys here: flag, lr, steps)");
  CHECK(root.issues().size() == 4);
}

TEST_CASE("ConfigReader: range rules name the rule and the value", "[config]") {
  mdqn::testing::TempDir dir;
  const auto f = dir.write("r.yaml", "gamma: 1.5\nn: 0\n");
  ConfigReader r(load_config_layers(f));
  double gamma = 0;
  int64_t n = 1;
  r.read("gamma", gamma, mdqn::config::in_range(0, 1));
  r.read("n", n, mdqn::config::at_least(1));
  r.finish();
  CHECK(error_of([&] { r.throw_if_issues(); }) ==
        f + ":1: gamma: expected a number in [0, 1], got '1.5'\n" + f + ":2: n: expected an integer >= 1, got '0'");
  CHECK(gamma == 0);  // a rejected value never replaces the default
}

TEST_CASE("ConfigReader: include composes files, later keys override earlier ones", "[config]") {
  mdqn::testing::TempDir dir;
  dir.write("base.yaml", "sec:\n  a: 1\n  b: 2\n");
  dir.write("mid.yaml", "include: base.yaml\nsec:\n  b: 3\n  c: 4\n");
  const auto top = dir.write("top.yaml", "include: [mid.yaml]\nsec:\n  c: 5\n");
  auto layers = load_config_layers(top);
  REQUIRE(layers.size() == 3);
  layers.push_back(parse_override("sec.a=10"));
  ConfigReader root(layers);
  ConfigReader r = root.child("sec");
  int64_t a = 0, b = 0, c = 0;
  r.read("a", a);
  r.read("b", b);
  r.read("c", c);
  r.finish();
  root.finish();
  REQUIRE_NOTHROW(root.throw_if_issues());
  CHECK(a == 10);
  CHECK(b == 3);
  CHECK(c == 5);
}

TEST_CASE("ConfigReader: an issue in an included file names that file", "[config]") {
  mdqn::testing::TempDir dir;
  const auto base = dir.write("base.yaml", "sec:\n  a: x\n");
  const auto top = dir.write("top.yaml", "include: base.yaml\nsec:\n  b: 1\n");
  ConfigReader root(load_config_layers(top));
  ConfigReader r = root.child("sec");
  int64_t a = 0, b = 0;
  r.read("a", a);
  r.read("b", b);
  r.finish();
  CHECK(error_of([&] { root.throw_if_issues(); }) == base + ":2: sec.a: expected an integer, got 'x'");
}

TEST_CASE("ConfigReader: include cycles, missing files, broken YAML and junk are clear errors", "[config]") {
  mdqn::testing::TempDir dir;
  const auto a = dir.write("a.yaml", "include: b.yaml\nx: 1\n");
  dir.write("b.yaml", "include: a.yaml\ny: 1\n");
  CHECK_THAT(error_of([&] { load_config_layers(a); }), Catch::Contains("include cycle"));
  const auto m = dir.write("m.yaml", "include: nope.yaml\n");
  CHECK(error_of([&] { load_config_layers(m); }) ==
        m + ":1: include: included file not found: " + (dir.path() / "nope.yaml").string());
  const auto broken = dir.write("broken.yaml", "a: [1, 2\nb: 3\n");
  CHECK_THAT(error_of([&] { load_config_layers(broken); }), Catch::StartsWith(broken + ":") && Catch::Contains("invalid YAML"));
  const auto empty = dir.write("empty.yaml", "");
  CHECK(error_of([&] { load_config_layers(empty); }) == empty + ": expected a mapping of config sections, got an empty document");
  const auto junk = dir.write("junk.yaml", std::string("\x01\x00\xff\xfe", 4));
  CHECK_THAT(error_of([&] { load_config_layers(junk); }), Catch::Contains("NUL bytes"));
  CHECK_THAT(error_of([&] { load_config_layers((dir.path() / "absent.yaml").string()); }), Catch::Contains("cannot open file"));
  const auto dup = dir.write("dup.yaml", "a: 1\na: 2\n");
  CHECK(error_of([&] { load_config_layers(dup); }) == dup + ":2: a: duplicate key");
}

TEST_CASE("ConfigReader: --set overrides are validated like file keys", "[config]") {
  CHECK_THAT(error_of([] { parse_override("novalue"); }), Catch::Contains("expected key.path=value"));
  CHECK_THAT(error_of([] { parse_override("a..b=1"); }), Catch::Contains("empty component"));
  ConfigReader r({parse_override("n=abc")});
  int64_t n = 0;
  r.read("n", n);
  CHECK(error_of([&] { r.throw_if_issues(); }) == "--set n=abc: n: expected an integer, got 'abc'");
}

TEST_CASE("ConfigReader: huge integers and wrong shapes are rejected", "[config]") {
  mdqn::testing::TempDir dir;
  const auto f = dir.write("h.yaml", "n: 99999999999999999999999\nsec: 3\nlist: {a: 1}\n");
  ConfigReader r(load_config_layers(f));
  int64_t n = 0;
  std::vector<double> list;
  r.read("n", n);
  r.child("sec");
  r.read("list", list);
  r.finish();
  const std::string msg = error_of([&] { r.throw_if_issues(); });
  CHECK_THAT(msg, Catch::Contains(f + ":1: n: expected an integer"));
  CHECK_THAT(msg, Catch::Contains(f + ":2: sec: expected a mapping, got '3'"));
  CHECK_THAT(msg, Catch::Contains(f + ":3: list: expected a list of numbers, got a mapping"));
}

// yaml-cpp 0.7's LoadAll loops forever on a document that starts with a stray ',' (found by
// libFuzzer): each of these must come back with an error, not hang (ctest's timeout would catch it).
TEST_CASE("ConfigReader: stray flow tokens and extra documents are errors, never a hang", "[config]") {
  mdqn::testing::TempDir dir;
  const std::pair<std::string, int> stray[] = {{",", 1}, {",#", 1}, {"  ,", 1}, {"# note\n, x\n", 2}, {"---\n,\n", 2}};
  for (const auto& [text, line] : stray) {
    const auto f = dir.write("stray.yaml", text);
    CHECK(error_of([&] { load_config_layers(f); }) ==
          f + ":" + std::to_string(line) + ": invalid YAML: unexpected token at the start of a document (a stray ',' ?)");
  }
  const auto two = dir.write("two.yaml", "a: 1\n---\nb: 2\n");
  CHECK(error_of([&] { load_config_layers(two); }) == two + ":2: more than one YAML document (---): a config is one document");
  const auto late = dir.write("late.yaml", "a: 1\n---\n,\n");
  CHECK_THAT(error_of([&] { load_config_layers(late); }), Catch::Contains("more than one YAML document"));
  const auto inc = dir.write("inc.yaml", "include: stray.yaml\n");
  CHECK_THAT(error_of([&] { load_config_layers(inc); }), Catch::Contains("(included from " + inc + ":1)"));
}
