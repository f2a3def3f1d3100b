#include "experiments/tables/json_value.h"

#include <catch2/catch.hpp>

using mdqn::experiments::JsonError;
using mdqn::experiments::JsonValue;
using mdqn::experiments::parse_json;

TEST_CASE("JSON: a summary.json document parses into typed values", "[experiments][tables][json]") {
  const JsonValue v = parse_json(
      R"({"env": "highway-fast-v0", "clip": 0.5, "seed": 3, "ok": true, "none": null,
          "metrics": {"mean_smoothed_return": 2.09e1, "neg": -0.021}, "list": [1, "a\n\u00e9\ud83d\ude00"]})",
      "s.json");
  REQUIRE(v.is_object());
  CHECK(v.find("env")->as_string() == "highway-fast-v0");
  CHECK(v.find("clip")->as_number() == 0.5);
  CHECK(v.find("seed")->as_number() == 3);
  CHECK(v.find("ok")->as_bool());
  CHECK(v.find("none")->is_null());
  CHECK(v.find("metrics")->find("mean_smoothed_return")->as_number() == 20.9);
  CHECK(v.find("metrics")->find("neg")->as_number() == -0.021);
  CHECK(v.find("list")->as_array().at(1).as_string() == "a\n\xc3\xa9\xf0\x9f\x98\x80");
  CHECK(v.find("missing") == nullptr);
  CHECK_THROWS_AS(v.find("env")->as_number(), std::logic_error);
}

TEST_CASE("JSON: malformed documents fail with source:line:column and what was expected", "[experiments][tables][json]") {
  CHECK_THROWS_WITH(parse_json("{\"a\": 1,}", "f.json"), Catch::Contains("f.json:1:9: expected a string key, got '}'"));
  CHECK_THROWS_WITH(parse_json("{\"a\": 1\n \"b\": 2}", "f.json"), Catch::Contains("f.json:2:2: expected ',' or '}'"));
  CHECK_THROWS_WITH(parse_json("{\"a\": NaN}", "f.json"), Catch::Contains("NaN and Infinity are not valid JSON"));
  CHECK_THROWS_WITH(parse_json("{\"a\": 1, \"a\": 2}", "f.json"), Catch::Contains("expected unique keys, got a second 'a'"));
  CHECK_THROWS_WITH(parse_json("{\"a\": 01}", "f.json"), Catch::Contains("expected ',' or '}'"));
  CHECK_THROWS_WITH(parse_json("{\"a\": 1} x", "f.json"), Catch::Contains("expected end of document"));
  CHECK_THROWS_WITH(parse_json("{\"a\": \"b", "f.json"), Catch::Contains("expected a closing '\"', got end of file"));
  CHECK_THROWS_WITH(parse_json("", "f.json"), Catch::Contains("f.json:1:1: expected a JSON value, got end of file"));
  CHECK_THROWS_WITH(parse_json("[1e999]", "f.json"), Catch::Contains("expected a number within double range"));
  CHECK_THROWS_AS(parse_json(std::string(1000, '['), "deep.json"), JsonError);
}
