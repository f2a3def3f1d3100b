#include "experiments/sweep/sweep_plan.h"

#include <catch2/catch.hpp>
#include <filesystem>

#include "core/experiment_config.h"
#include "experiments/sweep/populations.h"
#include "tests/support/temp_dir.h"

namespace fs = std::filesystem;
using namespace mdqn::experiments;

namespace {
SweepPlan quick_plan(const mdqn::testing::TempDir& tmp, const std::vector<std::string>& sets = {},
                     int64_t max_population = 1) {
  SweepSpec spec = load_sweep(std::string(MDQN_SOURCE_DIR) + "/experiments/configs/quick.yaml", sets);
  spec.out_dir = (tmp.path() / "out").string();
  return make_plan(spec, plan_sweep(spec), max_population);
}

// The one-run plan of the error cases below with one field replaced by `field_json`.
std::string one_run_plan(const std::string& field, const std::string& field_json) {
  std::string name = "\"a\"", dir = "\"/r/a\"", res = "{\"num_cpus\": 1, \"num_gpus\": 0}", version = "1";
  if (field == "name") name = field_json;
  if (field == "dir") dir = field_json;
  if (field == "resources") res = field_json;
  if (field == "version") version = field_json;
  return "{\"format\": \"mdqn-sweep-plan\", \"version\": " + version +
         ", \"sweep\": \"s\", \"sweep_dir\": \"/r\", \"sweep_yaml\": \"sweep: {}\\n\", \"runs\": [{\"name\": " + name +
         ", \"dir\": " + dir + ", \"resources\": " + res + ", \"config_yaml\": \"run: {}\\n\"}]}";
}
}  // namespace

TEST_CASE("sweep plan: quick.yaml expands into absolute run folders with resources and resolved configs",
          "[experiments][sweep][plan]") {
  mdqn::testing::TempDir tmp;
  const SweepPlan plan = quick_plan(tmp, {"run.threads=2"});
  REQUIRE(plan.runs.size() == 9);  // 2 models x 1 clip x 3 seeds + 3 random-baseline runs
  CHECK(plan.sweep == "quick");
  CHECK(plan.sweep_dir == (tmp.path() / "out" / "quick").lexically_normal().string());
  CHECK(plan.runs.front().name == "highway-fast-v0__mamba__full__clip0.5__seed0");
  CHECK(plan.runs.back().name == "highway-fast-v0__random__full__clip0__seed2");
  for (const auto& r : plan.runs) {
    CHECK(fs::path(r.dir).is_absolute());
    CHECK(fs::path(r.dir).filename() == r.name);
    CHECK(r.num_cpus == 2);  // run.threads
    CHECK(r.num_gpus == 0);  // run.device: cpu
  }
  // The config text is the run's resolved config: loading it back gives the same config again.
  const std::string file = tmp.write("config.yaml", plan.runs[3].config_yaml);
  const mdqn::core::ExperimentConfig cfg = mdqn::core::load_experiment(file);
  CHECK(cfg.run.seed == 0);
  CHECK(cfg.model.encoder == "dqn");
  CHECK(mdqn::core::to_yaml(cfg) == plan.runs[3].config_yaml);
}

TEST_CASE("sweep plan: write_plan and read_plan round-trip every field", "[experiments][sweep][plan]") {
  mdqn::testing::TempDir tmp;
  const SweepPlan plan = quick_plan(tmp);
  const std::string path = (tmp.path() / "sub" / "plan.json").string();
  write_plan(path, plan);
  CHECK_FALSE(fs::exists(tmp.path() / "sub" / ".plan.json.tmp"));
  const SweepPlan back = read_plan(path);
  CHECK(back.sweep == plan.sweep);
  CHECK(back.sweep_dir == plan.sweep_dir);
  CHECK(back.sweep_yaml == plan.sweep_yaml);
  REQUIRE(back.runs.size() == plan.runs.size());
  for (size_t i = 0; i < plan.runs.size(); ++i) {
    CHECK(back.runs[i].name == plan.runs[i].name);
    CHECK(back.runs[i].dir == plan.runs[i].dir);
    CHECK(back.runs[i].config_yaml == plan.runs[i].config_yaml);
    CHECK(back.runs[i].num_cpus == plan.runs[i].num_cpus);
    CHECK(back.runs[i].num_gpus == plan.runs[i].num_gpus);
  }
  CHECK(back.populations == plan.populations);
  CHECK(plan_to_json(back) == plan_to_json(plan));
  // Quotes, backslashes and control characters survive the JSON string encoding.
  SweepPlan odd = back;
  odd.runs[0].config_yaml = "a: \"q\\\"\"\n\tb: \x01\r\n";
  CHECK(plan_from_json(plan_to_json(odd), "odd.json").runs[0].config_yaml == odd.runs[0].config_yaml);
}

TEST_CASE("sweep plan: invalid plans fail naming the file and the field", "[experiments][sweep][plan]") {
  mdqn::testing::TempDir tmp;
  CHECK_NOTHROW(plan_from_json(one_run_plan("", ""), "p.json"));
  CHECK_THROWS_WITH(read_plan((tmp.path() / "none.json").string()), Catch::Contains("none.json (missing or not a file)"));
  CHECK_THROWS_AS(read_plan((tmp.path() / "none.json").string()), std::invalid_argument);
  CHECK_THROWS_WITH(plan_from_json("{\"format\": ", "p.json"), Catch::Contains("invalid plan: p.json:1:"));
  CHECK_THROWS_WITH(plan_from_json("[]", "p.json"), Catch::Contains("p.json: expected an object, got array"));
  CHECK_THROWS_WITH(plan_from_json("{\"format\": \"other\"}", "p.json"),
                    Catch::Contains("p.json: format: expected \"mdqn-sweep-plan\""));
  CHECK_THROWS_WITH(plan_from_json(one_run_plan("version", "3"), "p.json"), Catch::Contains("version: expected 1 or 2"));
  CHECK_THROWS_WITH(plan_from_json(one_run_plan("version", "2"), "p.json"),
                    Catch::Contains("populations: expected a array (missing)"));
  CHECK_THROWS_WITH(plan_from_json(one_run_plan("dir", "\"rel/a\""), "p.json"),
                    Catch::Contains("p.json: runs[0].dir: expected an absolute path, got 'rel/a'"));
  CHECK_THROWS_WITH(plan_from_json(one_run_plan("name", "3"), "p.json"),
                    Catch::Contains("runs[0].name: expected a string, got number"));
  CHECK_THROWS_WITH(plan_from_json(one_run_plan("resources", "{\"num_cpus\": -1, \"num_gpus\": 0}"), "p.json"),
                    Catch::Contains("runs[0].resources.num_cpus: expected a number >= 0, got -1"));
  CHECK_THROWS_WITH(plan_from_json(one_run_plan("resources", "{\"num_cpus\": 1, \"num_gpus\": 0, \"gpu\": 1}"), "p.json"),
                    Catch::Contains("runs[0].resources.gpu: unknown key"));
  CHECK_THROWS_WITH(plan_from_json(one_run_plan("resources", "{\"num_cpus\": 1}"), "p.json"),
                    Catch::Contains("runs[0].resources.num_gpus: expected a number (missing)"));
  // Two entries for one run would train it twice into the same folder.
  std::string twice = one_run_plan("", "");
  const auto open = twice.find("[{") + 1, close = twice.rfind("}]") + 1;
  const std::string entry = twice.substr(open, close - open);
  twice.insert(close, ", " + entry);
  CHECK_THROWS_WITH(plan_from_json(twice, "p.json"), Catch::Contains("runs[1].name: expected unique run names"));
}

TEST_CASE("sweep plan: runs are grouped into populations, which round-trip and are checked", "[experiments][sweep][plan]") {
  mdqn::testing::TempDir tmp;
  // One process per run by default; --population auto groups the compatible runs: the 3 Mamba
  // seeds, the 3 DQN seeds and the 3 random baselines.
  const SweepPlan single = quick_plan(tmp);
  CHECK(single.populations.size() == single.runs.size());
  const SweepPlan grouped = quick_plan(tmp, {}, /*max_population=*/0);
  REQUIRE(grouped.populations.size() == 3);
  for (const auto& g : grouped.populations) {
    REQUIRE(g.size() == 3);
    const std::string model = grouped.runs[g[0]].name.substr(0, grouped.runs[g[0]].name.find("__clip"));
    for (size_t i : g) CHECK(grouped.runs[i].name.rfind(model, 0) == 0);
  }
  CHECK(quick_plan(tmp, {}, 2).populations.size() == 6);  // at most 2 runs each: 2 + 1 per model
  // auto: on the CPU the Mamba runs train alone, the DQN runs and the baselines as populations; on
  // CUDA every compatible group is one population.
  const SweepPlan cpu_auto = quick_plan(tmp, {}, mdqn::experiments::kAutoPopulation);
  REQUIRE(cpu_auto.populations.size() == 5);
  for (const auto& g : cpu_auto.populations)
    CHECK(g.size() == (cpu_auto.runs[g[0]].name.find("__mamba__") != std::string::npos ? 1u : 3u));
  CHECK(quick_plan(tmp, {"run.device=cuda"}, mdqn::experiments::kAutoPopulation).populations == grouped.populations);
  CHECK(plan_from_json(plan_to_json(grouped), "p.json").populations == grouped.populations);
  // A version-1 plan (no populations) runs each run alone.
  CHECK(plan_from_json(one_run_plan("", ""), "p.json").populations == std::vector<std::vector<size_t>>{{0}});
  auto with_populations = [](const std::string& groups) {
    std::string p = one_run_plan("version", "2");
    return p.substr(0, p.size() - 1) + ", \"populations\": " + groups + "}";
  };
  CHECK(plan_from_json(with_populations("[[\"a\"]]"), "p.json").populations.size() == 1);
  CHECK_THROWS_WITH(plan_from_json(with_populations("[[\"b\"]]"), "p.json"),
                    Catch::Contains("p.json: populations[0][0]: no run named 'b'"));
  CHECK_THROWS_WITH(plan_from_json(with_populations("[[\"a\"], [\"a\"]]"), "p.json"),
                    Catch::Contains("populations[1][0]: run 'a' is in a second population"));
  CHECK_THROWS_WITH(plan_from_json(with_populations("[]"), "p.json"),
                    Catch::Contains("populations: run 'a' is in no population"));
  CHECK_THROWS_WITH(plan_from_json(with_populations("[[]]"), "p.json"),
                    Catch::Contains("populations[0]: expected a non-empty array of run names"));
}
