// The population trainer end to end on highway-fast-v0: runs trained together write exactly what
// each would write alone; a killed population resumes every member to the uninterrupted result; a
// member that turns non-finite stops alone while the others finish; a damaged checkpoint and
// incompatible runs are refused with errors that name the file or the key.
#include "core/trainer.h"

#include <catch2/catch.hpp>
#include <sys/resource.h>

#include <csignal>

#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/experiment_config.h"
#include "tests/support/run_output.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tiny_run.h"
#include "models/mamba_block.h"

namespace fs = std::filesystem;
using mdqn::core::ExperimentConfig;
using mdqn::core::PopulationRun;

using mdqn::testing::without_timing_csv;
using mdqn::testing::without_wall;

namespace {
std::string slurp(const fs::path& p) { return mdqn::testing::read_bytes(p.string()); }

// The shared tiny run, evaluated every 100 steps, at the given clip and a learning rate that moves
// the parameters within its few updates.
ExperimentConfig tiny(const std::string& encoder, int64_t steps, int64_t seed, double clip) {
  ExperimentConfig c = mdqn::testing::tiny_config(encoder, steps, seed);
  c.run.name = encoder + "-s" + std::to_string(seed);
  c.run.eval_every = 100;
  c.agent.grad_clip = clip;
  c.agent.lr = 2e-3;
  return c;
}

std::vector<PopulationRun> population(const fs::path& root, const std::string& encoder, int64_t steps) {
  std::vector<PopulationRun> runs;
  const double clips[3] = {0.1, 0.5, 1.0};
  for (int64_t s = 0; s < 3; ++s) {
    ExperimentConfig c = tiny(encoder, steps, s, clips[s]);
    if (s == 2) c.replay.sampler = "uniform";  // a no_per member among PER ones
    runs.push_back({c, (root / c.run.name).string()});
  }
  return runs;
}

mdqn::core::PopulationOptions quiet() {
  mdqn::core::PopulationOptions o;
  o.show_progress = false;
  return o;
}

void check_same_run(const std::string& a, const std::string& b) {
  INFO(a << " vs " << b);
  CHECK(without_timing_csv(slurp(fs::path(a) / "metrics.csv")) == without_timing_csv(slurp(fs::path(b) / "metrics.csv")));
  CHECK(without_wall(slurp(fs::path(a) / "summary.json")) == without_wall(slurp(fs::path(b) / "summary.json")));
}

struct Killed {};
}  // namespace

TEST_CASE("Population trainer: each run of a population writes what it writes alone", "[core][population][slow]") {
  for (const std::string enc : {"dqn", "mamba"}) {
    DYNAMIC_SECTION(enc) {
      mdqn::testing::TempDir dir;
      const auto runs = population(dir.path() / "pop", enc, 220);
      const auto results = mdqn::core::train_population(runs, quiet());
      for (size_t m = 0; m < runs.size(); ++m) {
        REQUIRE(results[m].finished);
        CHECK(results[m].error.empty());
        const std::string alone = (dir.path() / "alone" / runs[m].config.run.name).string();
        mdqn::core::TrainOptions o;
        o.show_progress = false;
        mdqn::core::train(runs[m].config, alone, o);
        check_same_run(runs[m].dir, alone);
        CHECK(fs::exists(fs::path(runs[m].dir) / "model.pt"));
        CHECK(fs::exists(fs::path(runs[m].dir) / "train.log"));
        CHECK_FALSE(fs::exists(fs::path(runs[m].dir) / "checkpoint"));
      }
      // The members differ (seeds, clips, samplers).
      CHECK(slurp(fs::path(runs[0].dir) / "metrics.csv") != slurp(fs::path(runs[1].dir) / "metrics.csv"));
    }
  }
}

TEST_CASE("Population trainer: a killed population resumes every member to the uninterrupted result",
          "[core][population][slow]") {
  mdqn::testing::TempDir dir;
  auto runs = population(dir.path() / "straight", "lstm", 300);
  for (auto& r : runs) r.config.run.checkpoint_every = 60;
  mdqn::core::train_population(runs, quiet());
  auto killed = population(dir.path() / "killed", "lstm", 300);
  for (auto& r : killed) r.config.run.checkpoint_every = 60;
  // Killed in the middle of an episode of member 1, two checkpoints in: each member resumes its
  // own interrupted episode from its seed and actions.
  auto opts = quiet();
  opts.on_step = [](int64_t step) {
    if (step == 157) throw Killed{};
  };
  CHECK_THROWS_AS(mdqn::core::train_population(killed, opts), Killed);
  for (const auto& r : killed) {
    CHECK(fs::exists(fs::path(r.dir) / "checkpoint" / "state.txt"));
    CHECK_FALSE(fs::exists(fs::path(r.dir) / "summary.json"));
  }
  mdqn::core::train_population(killed, quiet());
  for (size_t m = 0; m < runs.size(); ++m) check_same_run(killed[m].dir, runs[m].dir);
}

TEST_CASE("Population trainer: a non-finite member stops alone and the others finish", "[core][population][slow]") {
  mdqn::testing::TempDir dir;
  const auto straight = population(dir.path() / "straight", "dqn", 200);
  mdqn::core::train_population(straight, quiet());
  const auto runs = population(dir.path() / "nan", "dqn", 200);
  auto opts = quiet();
  opts.before_update = [](mdqn::models::QNetwork& online, mdqn::models::QNetwork&, int64_t update) {
    if (update != 60) return;
    torch::NoGradGuard no_grad;
    online->parameters()[0].select(0, 1).view(-1)[0] = std::numeric_limits<float>::quiet_NaN();
  };
  const auto results = mdqn::core::train_population(runs, opts);
  CHECK(results[0].finished);
  CHECK(results[2].finished);
  CHECK_FALSE(results[1].finished);
  CHECK(results[1].error.find("non-finite Q-values") != std::string::npos);
  CHECK(results[1].error.find("update 60") != std::string::npos);
  CHECK_FALSE(fs::exists(fs::path(runs[1].dir) / "summary.json"));
  CHECK(slurp(fs::path(runs[1].dir) / "train.log").find("stopped: non-finite") != std::string::npos);
  check_same_run(runs[0].dir, straight[0].dir);
  check_same_run(runs[2].dir, straight[2].dir);
}

TEST_CASE("Population trainer: a damaged checkpoint file is named, never a crash", "[core][population][slow]") {
  mdqn::testing::TempDir dir;
  auto runs = population(dir.path() / "p", "dqn", 200);
  for (auto& r : runs) r.config.run.checkpoint_every = 50;
  auto opts = quiet();
  opts.on_step = [](int64_t step) {
    if (step == 120) throw Killed{};
  };
  CHECK_THROWS_AS(mdqn::core::train_population(runs, opts), Killed);
  for (const char* file : {"online.pt", "optimizer.pt", "replay.bin", "state.txt"}) {
    DYNAMIC_SECTION(file) {
      const fs::path victim = fs::path(runs[1].dir) / "checkpoint" / file;
      const std::string bytes = slurp(victim);
      {
        std::ofstream out(victim, std::ios::binary | std::ios::trunc);
        out << bytes.substr(0, bytes.size() / 2);
      }
      try {
        mdqn::core::train_population(runs, quiet());
        FAIL("no error for a truncated " << file);
      } catch (const std::exception& e) {
        const std::string what = e.what();
        INFO(what);
        CHECK(what.find(victim.string()) != std::string::npos);
        CHECK(what.find("truncated or corrupt") != std::string::npos);
      }
      std::ofstream(victim, std::ios::binary | std::ios::trunc) << bytes;  // repaired: it resumes
      const auto results = mdqn::core::train_population(runs, quiet());
      for (const auto& r : results) CHECK(r.finished);
    }
  }
}

TEST_CASE("Population trainer: incompatible runs are refused, complete ones skipped", "[core][population]") {
  mdqn::testing::TempDir dir;
  auto runs = population(dir.path() / "p", "dqn", 120);
  runs[2].config.run.total_steps = 150;
  CHECK_THROWS_WITH(mdqn::core::train_population(runs, quiet()),
                    Catch::Contains("run.total_steps: 120 vs 150") && Catch::Contains("dqn-s2"));
  runs[2].config.run.total_steps = 120;
  runs[1].config.model.encoder = "lstm";
  CHECK_THROWS_WITH(mdqn::core::train_population(runs, quiet()), Catch::Contains("model.encoder: dqn vs lstm"));
  runs[1].config.model.encoder = "dqn";
  runs[1].config.model.options<mdqn::models::MambaConfig>().d_state = 16;
  CHECK_THROWS_WITH(mdqn::core::train_population(runs, quiet()), Catch::Contains("model.mamba.d_state: 8 vs 16"));
  runs[1].config.model.options<mdqn::models::MambaConfig>().d_state = 8;
  const auto first = mdqn::core::train_population({runs[0]}, quiet());
  CHECK(first[0].finished);
  const std::string summary = slurp(fs::path(runs[0].dir) / "summary.json");
  const auto all = mdqn::core::train_population(runs, quiet());
  CHECK(all[0].skipped);
  CHECK(all[1].finished);
  CHECK(all[2].finished);
  CHECK(slurp(fs::path(runs[0].dir) / "summary.json") == summary);
}

// A write that fails while a checkpoint is written (the disk fills up): the file size limit makes
// every write past 64 KiB fail with EFBIG from the first checkpoint after it is set, as ENOSPC would.
// The previous checkpoint must stay complete and loadable, the error must name the file, and the run
// must resume from that checkpoint to the uninterrupted result once writes work again.
TEST_CASE("Population trainer: a failed checkpoint write keeps the previous checkpoint", "[core][population][slow]") {
  mdqn::testing::TempDir dir;
  auto straight = population(dir.path() / "straight", "dqn", 260);
  for (auto& r : straight) r.config.run.checkpoint_every = 100;
  mdqn::core::train_population(straight, quiet());
  auto runs = population(dir.path() / "full", "dqn", 260);
  for (auto& r : runs) r.config.run.checkpoint_every = 100;
  rlimit before{};
  REQUIRE(getrlimit(RLIMIT_FSIZE, &before) == 0);
  std::signal(SIGXFSZ, SIG_IGN);  // a write past the limit then fails with EFBIG instead of killing
  auto opts = quiet();
  opts.on_step = [&](int64_t step) {
    if (step != 150) return;
    rlimit small = before;
    small.rlim_cur = 64 * 1024;
    REQUIRE(setrlimit(RLIMIT_FSIZE, &small) == 0);
  };
  std::string what;
  try {
    mdqn::core::train_population(runs, opts);
  } catch (const std::exception& e) {
    what = e.what();
  }
  REQUIRE(setrlimit(RLIMIT_FSIZE, &before) == 0);
  INFO(what);
  CHECK(what.find("checkpoint file " + runs[0].dir + "/checkpoint.new/") != std::string::npos);
  CHECK(what.find("disk full") != std::string::npos);
  for (const auto& r : runs) {
    CHECK_FALSE(fs::exists(fs::path(r.dir) / "checkpoint.new"));
    CHECK(slurp(fs::path(r.dir) / "checkpoint" / "state.txt").find("\n100 ") != std::string::npos);
    CHECK_FALSE(fs::exists(fs::path(r.dir) / "summary.json"));
  }
  mdqn::core::train_population(runs, quiet());
  for (size_t m = 0; m < runs.size(); ++m) check_same_run(runs[m].dir, straight[m].dir);
}
