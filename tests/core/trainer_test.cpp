#include "core/trainer.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/experiment_config.h"
#include "tests/support/run_output.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tiny_run.h"
#include "models/encoders/transformer.h"
#include "models/encoders/encoder_kind.h"

namespace fs = std::filesystem;
using mdqn::core::ExperimentConfig;

using mdqn::testing::without_timing_csv;
using mdqn::testing::without_wall;

namespace {
using mdqn::testing::Killed;

std::string slurp(const fs::path& p) { return mdqn::testing::read_bytes(p.string()); }
ExperimentConfig tiny(const std::string& encoder, int64_t steps) { return mdqn::testing::tiny_config(encoder, steps); }
mdqn::core::TrainOptions quiet() { return mdqn::testing::quiet_options(); }
}  // namespace

// The actor decides on the last T observations: at an episode start the first one repeated, then
// the window slides by one observation per step. (It once stayed at the episode's first
// observation for the whole episode, so every agent acted blind while greedy evaluation, which has
// its own loop, looked fine.)
TEST_CASE("Trainer: the actor's window slides with the episode", "[core][trainer]") {
  mdqn::testing::TempDir dir;
  ExperimentConfig c = tiny("dqn", 150);
  std::vector<std::vector<float>> windows;
  std::vector<int64_t> starts{0};
  auto opts = quiet();
  opts.on_act = [&](int64_t step, const std::vector<float>& w) {
    REQUIRE(step == static_cast<int64_t>(windows.size()));
    windows.push_back(w);
  };
  opts.on_episode = [&](const mdqn::core::EpisodeRow& row) { starts.push_back(row.step); };
  mdqn::core::train(c, (dir.path() / "w").string(), opts);
  REQUIRE(windows.size() == 150);
  const size_t T = static_cast<size_t>(c.agent.sequence_length), n = windows[0].size() / T;
  int64_t moved = 0, inside = 0;
  for (size_t k = 0; k < windows.size(); ++k) {
    const auto& w = windows[k];
    if (std::find(starts.begin(), starts.end(), static_cast<int64_t>(k)) != starts.end()) {
      for (size_t t = 1; t < T; ++t) CHECK(std::equal(w.begin(), w.begin() + n, w.begin() + t * n));
      continue;
    }
    const auto& prev = windows[k - 1];
    CHECK(std::equal(w.begin(), w.end() - n, prev.begin() + n));  // older slots shifted by one
    ++inside;
    if (!std::equal(w.end() - n, w.end(), prev.end() - n)) ++moved;
  }
  CHECK(inside > 50);
  CHECK(moved > inside / 2);  // the newest slot holds a new observation
}

TEST_CASE("Trainer: each encoder trains end to end and writes a complete run directory", "[core][trainer][slow]") {
  for (const std::string enc : mdqn::models::encoder_names()) {
    DYNAMIC_SECTION(enc) {
      mdqn::testing::TempDir dir;
      const auto run = (dir.path() / enc).string();
      const auto s = mdqn::core::train(tiny(enc, 200), run, quiet());
      CHECK(s.steps == 200);
      CHECK(s.metrics.at("updates") == 150);  // one update per step after learning_starts
      CHECK(std::isfinite(s.metrics.at("mean_smoothed_return")));
      CHECK(std::isfinite(s.metrics.at("mean_smoothed_td_loss")));
      CHECK(fs::exists(fs::path(run) / "summary.json"));
      CHECK(fs::exists(fs::path(run) / "config.yaml"));
      CHECK(fs::exists(fs::path(run) / "model.pt"));
      CHECK_FALSE(fs::exists(fs::path(run) / "checkpoint"));
      const std::string csv = slurp(fs::path(run) / "metrics.csv");
      CHECK(csv.rfind(mdqn::core::MetricsCsv::header(), 0) == 0);
      CHECK(std::count(csv.begin(), csv.end(), '\n') >= 2);
    }
  }
}

// The TensorBoard-smoothed scores, recomputed here from metrics.csv by another hand than
// core/score_metrics.cpp: its own CSV split, its own loop of TensorBoard's formula.
TEST_CASE("Trainer: summary.json holds late and final smoothed returns recomputed from metrics.csv",
          "[core][trainer]") {
  mdqn::testing::TempDir dir;
  ExperimentConfig c = tiny("dqn", 200);
  const auto run = (dir.path() / "scores").string();
  const auto s = mdqn::core::train(c, run, quiet());
  std::stringstream csv(slurp(fs::path(run) / "metrics.csv"));
  std::string line;
  std::getline(csv, line);  // header: step,episode,episode_return,...
  std::vector<int64_t> steps;
  std::vector<double> returns;
  while (std::getline(csv, line)) {
    const size_t a = line.find(','), b = line.find(',', a + 1), e = line.find(',', b + 1);
    steps.push_back(std::stoll(line.substr(0, a)));
    returns.push_back(std::stod(line.substr(b + 1, e - b - 1)));
  }
  REQUIRE(steps.size() >= 3);
  const double w = c.run.smoothing;  // 0.9
  REQUIRE(std::any_of(returns.begin(), returns.end(), [&](double r) { return r != returns[0]; }));  // not constant
  double last = 0, late_sum = 0, smoothed = 0;
  int late_n = 0;
  for (size_t i = 0; i < returns.size(); ++i) {
    last = w * last + (1 - w) * returns[i];
    smoothed = last / (1 - std::pow(w, static_cast<double>(i + 1)));
    if (steps[i] * 10 > 7 * c.run.total_steps) late_sum += smoothed, ++late_n;  // end step > 140
  }
  REQUIRE(late_n > 0);
  CHECK(s.metrics.at("late_smoothed_return") == Approx(late_sum / late_n).epsilon(1e-12));
  CHECK(s.metrics.at("final_smoothed_return") == Approx(smoothed).epsilon(1e-12));
  CHECK(s.metrics.at("mean_smoothed_return") != s.metrics.at("late_smoothed_return"));  // a different score
  const std::string json = slurp(fs::path(run) / "summary.json");
  CHECK(json == s.to_json());
  CHECK_THAT(json, Catch::Contains("\"late_smoothed_return\": ") && Catch::Contains("\"final_smoothed_return\": "));
}

TEST_CASE("Trainer: the same seed gives identical metrics on CPU", "[core][trainer][slow]") {
  mdqn::testing::TempDir dir;
  mdqn::core::train(tiny("mamba", 150), (dir.path() / "a").string(), quiet());
  mdqn::core::train(tiny("mamba", 150), (dir.path() / "b").string(), quiet());
  CHECK(without_timing_csv(slurp(dir.path() / "a" / "metrics.csv")) ==
        without_timing_csv(slurp(dir.path() / "b" / "metrics.csv")));
  CHECK(without_wall(slurp(dir.path() / "a" / "summary.json")) == without_wall(slurp(dir.path() / "b" / "summary.json")));
}

TEST_CASE("Trainer: a killed run resumes from its checkpoint to the uninterrupted result", "[core][trainer][slow]") {
  mdqn::testing::TempDir dir;
  ExperimentConfig c = tiny("lstm", 300);
  c.run.checkpoint_every = 60;
  mdqn::core::train(c, (dir.path() / "straight").string(), quiet());

  const auto run = (dir.path() / "killed").string();
  auto opts = quiet();
  opts.on_episode = [](const mdqn::core::EpisodeRow& row) {
    if (row.step > 170) throw Killed{};
  };
  CHECK_THROWS_AS(mdqn::core::train(c, run, opts), Killed);
  CHECK(fs::exists(fs::path(run) / "checkpoint" / "state.txt"));
  CHECK_FALSE(fs::exists(fs::path(run) / "summary.json"));
  mdqn::core::train(c, run, quiet());
  CHECK(without_timing_csv(slurp(fs::path(run) / "metrics.csv")) ==
        without_timing_csv(slurp(dir.path() / "straight" / "metrics.csv")));
  CHECK(without_wall(slurp(fs::path(run) / "summary.json")) ==
        without_wall(slurp(dir.path() / "straight" / "summary.json")));
}

TEST_CASE("Trainer: a complete run is not repeated", "[core][trainer][slow]") {
  mdqn::testing::TempDir dir;
  const auto run = (dir.path() / "r").string();
  mdqn::core::train(tiny("dqn", 100), run, quiet());
  const std::string before = slurp(fs::path(run) / "summary.json");
  mdqn::core::train(tiny("dqn", 100), run, quiet());
  CHECK(slurp(fs::path(run) / "summary.json") == before);
}

TEST_CASE("Trainer: a non-finite loss stops the run with a clear message", "[core][trainer][slow]") {
  mdqn::testing::TempDir dir;
  ExperimentConfig c = tiny("dqn", 120);
  c.agent.lr = 1e30;  // diverges within a few updates
  c.agent.grad_clip = 0;
  c.agent.optimizer = "adam";
  c.agent.adam_eps = 1e-30;
  const auto run = (dir.path() / "nan").string();
  CHECK_THROWS_WITH(mdqn::core::train(c, run, quiet()), Catch::Contains("non-finite") && Catch::Contains("at step"));
  CHECK_FALSE(fs::exists(fs::path(run) / "summary.json"));
}

// Fault injection: one NaN weight at update 150 must stop the run there, naming the quantity, and
// the checkpoint left on disk must be the last good one: resuming from it without the fault gives
// exactly the uninterrupted run.
TEST_CASE("Trainer: an injected NaN stops the run and keeps the last good checkpoint", "[core][trainer][slow]") {
  mdqn::testing::TempDir dir;
  ExperimentConfig c = tiny("dqn", 300);
  c.run.checkpoint_every = 60;
  mdqn::core::train(c, (dir.path() / "straight").string(), quiet());
  for (const std::string net : {"online", "target"}) {
    DYNAMIC_SECTION(net) {
      const auto run = (dir.path() / net).string();
      auto opts = quiet();
      opts.before_update = [net](mdqn::models::QNetwork& online, mdqn::models::QNetwork& target, int64_t update) {
        if (update != 150) return;
        torch::NoGradGuard no_grad;
        (net == "online" ? online : target)->parameters()[0].view(-1)[0] = std::numeric_limits<float>::quiet_NaN();
      };
      const std::string what = net == "online" ? "non-finite Q-values" : "non-finite TD targets";
      CHECK_THROWS_WITH(mdqn::core::train(c, run, opts), Catch::Contains(what) && Catch::Contains("update 150"));
      CHECK(fs::exists(fs::path(run) / "checkpoint" / "state.txt"));
      CHECK_FALSE(fs::exists(fs::path(run) / "summary.json"));
      mdqn::core::train(c, run, quiet());
      CHECK(without_timing_csv(slurp(fs::path(run) / "metrics.csv")) ==
            without_timing_csv(slurp(dir.path() / "straight" / "metrics.csv")));
      CHECK(without_wall(slurp(fs::path(run) / "summary.json")) ==
            without_wall(slurp(dir.path() / "straight" / "summary.json")));
    }
  }
}

// Dropout draws from LibTorch's global CPU generator, which the checkpoint must carry.
TEST_CASE("Trainer: a run with dropout resumes to the uninterrupted result", "[core][trainer][slow]") {
  mdqn::testing::TempDir dir;
  ExperimentConfig c = tiny("transformer", 240);
  c.model.options<mdqn::models::TransformerConfig>().dropout = 0.2;
  c.run.checkpoint_every = 60;
  mdqn::core::train(c, (dir.path() / "straight").string(), quiet());
  const auto run = (dir.path() / "killed").string();
  auto opts = quiet();
  opts.on_episode = [](const mdqn::core::EpisodeRow& row) {
    if (row.step > 150) throw Killed{};
  };
  CHECK_THROWS_AS(mdqn::core::train(c, run, opts), Killed);
  mdqn::core::train(c, run, quiet());
  CHECK(without_timing_csv(slurp(fs::path(run) / "metrics.csv")) ==
        without_timing_csv(slurp(dir.path() / "straight" / "metrics.csv")));
  CHECK(without_wall(slurp(fs::path(run) / "summary.json")) ==
        without_wall(slurp(dir.path() / "straight" / "summary.json")));
}

TEST_CASE("Trainer: baseline policies act without learning", "[core][trainer]") {
  mdqn::testing::TempDir dir;
  ExperimentConfig c = tiny("mamba", 90);
  c.run.baseline_policy = "constant:4";
  const auto s = mdqn::core::train(c, (dir.path() / "b").string(), quiet());
  CHECK(s.model == "constant:4");
  CHECK(s.metrics.at("updates") == 0);
  c.run.baseline_policy = "constant:9";
  CHECK_THROWS_WITH(mdqn::core::train(c, (dir.path() / "c").string(), quiet()), Catch::Contains("not an action"));
}
