#include "core/run_files.h"

#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/file_tree.h"
#include "tests/support/temp_dir.h"

TEST_CASE("Run files: atomic writes leave no temporary file behind", "[core][run_files]") {
  mdqn::testing::TempDir dir;
  const auto p = (dir.path() / "summary.json").string();
  mdqn::core::write_file_atomic(p, "one");
  mdqn::core::write_file_atomic(p, "two");
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  CHECK(s.str() == "two");
  CHECK(mdqn::core::list_directory(dir.path().string()) == std::vector<std::string>{"summary.json"});
  CHECK_THROWS_WITH(mdqn::core::write_file_atomic((dir.path() / "no" / "x").string(), "t"), Catch::Contains("cannot write"));
}

TEST_CASE("Run files: summary JSON has the contract's keys, NaN as null", "[core][run_files]") {
  mdqn::core::RunSummary s;
  s.env = "highway-fast-v0";
  s.model = "mamba";
  s.variant = "full";
  s.clip = 0.5;
  s.seed = 3;
  s.steps = 20000;
  s.metrics["mean_smoothed_return"] = 20.5;
  s.metrics["final_eval_return"] = std::numeric_limits<double>::quiet_NaN();
  s.wall_seconds = 812;
  CHECK(s.to_json() ==
        "{\"env\": \"highway-fast-v0\", \"model\": \"mamba\", \"variant\": \"full\", \"clip\": 0.5, \"seed\": 3,\n"
        " \"steps\": 20000, \"metrics\": {\"final_eval_return\": null, \"mean_smoothed_return\": 20.5},\n"
        " \"wall_seconds\": 812}\n");
}

TEST_CASE("Run files: metrics CSV is cut back to a checkpoint step, torn lines dropped", "[core][run_files]") {
  mdqn::testing::TempDir dir;
  const auto p = dir.write("metrics.csv", std::string(mdqn::core::MetricsCsv::header()) +
                                              "\n10,0,1,1,10,,,1,0.4,100\n20,1,2,1.1,10,0.5,0.5,0.9,0.4,100\n30,2,3");
  mdqn::core::MetricsCsv::truncate_after(p, 20);
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  CHECK(s.str() == std::string(mdqn::core::MetricsCsv::header()) + "\n10,0,1,1,10,,,1,0.4,100\n20,1,2,1.1,10,0.5,0.5,0.9,0.4,100\n");
}

TEST_CASE("Run files: metrics rows reach the file once flush_seconds have passed, without a flush() call",
          "[core][run_files]") {
  mdqn::testing::TempDir dir;
  const auto p = (dir.path() / "metrics.csv").string();
  auto lines = [&] {
    std::ifstream f(p);
    std::string line;
    int n = 0;
    while (std::getline(f, line)) ++n;
    return n;
  };
  mdqn::core::EpisodeRow row;
  row.step = 10;
  {
    mdqn::core::MetricsCsv buffered(p, 3600.0);
    buffered.append(row);
    CHECK(lines() == 1);  // header only: the row waits in the buffer
    buffered.flush();
    CHECK(lines() == 2);
  }
  mdqn::core::MetricsCsv immediate(p, 0.0);  // a killed run keeps every row written so far
  row.step = 20;
  immediate.append(row);
  CHECK(lines() == 3);
}
