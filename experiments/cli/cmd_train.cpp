#include <filesystem>
#include <iostream>

#include "core/experiment_config.h"
#include "core/trainer.h"
#include "experiments/cli/commands.h"
#include "experiments/sweep/stop_with_parent.h"

namespace mdqn::experiments {

void add_train_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "train",
      "Train one run from an experiment YAML (resumes from its checkpoint). Several CONFIGs train together as one "
      "population, in lockstep in this process: each keeps its own run directory (docs/population.md)");
  static std::vector<std::string> files, run_dirs, overrides;
  static bool fresh = false, quiet = false;
  static std::string out;
  static int64_t parent_pid = 0;
  cmd->add_option("CONFIG", files, "experiment YAML (see experiments/configs/); several: one population of their runs")
      ->required();
  cmd->add_option("--set", overrides, "override a key of every CONFIG, e.g. --set model.encoder=lstm (repeatable)");
  cmd->add_option("--run-dir", run_dirs,
                  "run directory, once per CONFIG in the same order (default: <run.out_dir>/<run.name>)");
  cmd->add_option("--out", out, "output folder: each run goes to OUT/<run.name> (default: run.out_dir, results/)");
  cmd->add_flag("--fresh", fresh, "ignore existing checkpoints and start over");
  cmd->add_flag("--quiet", quiet, "no progress line");
  cmd->add_option("--stop-with-parent", parent_pid,
                  "end (SIGTERM) when process PID, this one's parent, exits however it exits; `mdqn sweep` passes "
                  "its own pid, so that no run trains on after its sweep is killed")
      ->check(CLI::PositiveNumber);
  cmd->callback([&exit_code] {
    if (parent_pid > 0) stop_when_parent_exits(static_cast<pid_t>(parent_pid));
    if (!run_dirs.empty() && run_dirs.size() != files.size())
      throw std::invalid_argument("train: " + std::to_string(run_dirs.size()) + " --run-dir for " +
                                  std::to_string(files.size()) + " CONFIGs (give one per CONFIG, or none)");
    std::vector<core::PopulationRun> runs;
    for (size_t i = 0; i < files.size(); ++i) {
      core::ExperimentConfig cfg = core::load_experiment(files[i], overrides);
      const std::string base = out.empty() ? cfg.run.out_dir : out;
      std::string dir = run_dirs.empty() ? (std::filesystem::path(base) / cfg.run.name).string() : run_dirs[i];
      for (const auto& r : runs)
        if (r.dir == dir)
          throw std::invalid_argument("train: two CONFIGs write to the same run directory " + dir +
                                      " (give each run its own run.name or --run-dir)");
      runs.push_back({std::move(cfg), std::move(dir)});
    }
    core::PopulationOptions opts;
    opts.resume = !fresh;
    opts.show_progress = !quiet;
    const std::vector<core::PopulationResult> results = core::train_population(runs, opts);
    int failed = 0;
    for (size_t i = 0; i < runs.size(); ++i) {
      const core::PopulationResult& r = results[i];
      if (!r.error.empty()) {
        ++failed;
        std::cerr << "failed: " << runs[i].dir << ": " << r.error << "\n";
        continue;
      }
      std::cout << "results: " << runs[i].dir << "/summary.json, metrics: " << runs[i].dir << "/metrics.csv\n";
      if (!r.skipped && runs.size() == 1) std::cout << r.summary.to_json();
    }
    exit_code = failed ? kExitFailure : kExitOk;
  });
}

}  // namespace mdqn::experiments
