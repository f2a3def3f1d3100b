#include <filesystem>
#include <iostream>

#include "core/experiment_config.h"
#include "core/trainer.h"
#include "experiments/cli/commands.h"

namespace mdqn::experiments {

void add_train_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("train", "Train one run from an experiment YAML (resumes from its checkpoint)");
  static std::string file, run_dir;
  static std::vector<std::string> overrides;
  static bool fresh = false, quiet = false;
  cmd->add_option("CONFIG", file, "experiment YAML (see experiments/configs/)")->required();
  cmd->add_option("--set", overrides, "override a key, e.g. --set model.encoder=lstm (repeatable)");
  cmd->add_option("--run-dir", run_dir, "run directory (default: <run.out_dir>/<run.name>)");
  static std::string out;
  cmd->add_option("--out", out, "output folder: the run goes to OUT/<run.name> (default: run.out_dir, results/)");
  cmd->add_flag("--fresh", fresh, "ignore an existing checkpoint and start over");
  cmd->add_flag("--quiet", quiet, "no progress line");
  cmd->callback([&exit_code] {
    const core::ExperimentConfig cfg = core::load_experiment(file, overrides);
    const std::string base = out.empty() ? cfg.run.out_dir : out;
    const std::string dir = run_dir.empty() ? (std::filesystem::path(base) / cfg.run.name).string() : run_dir;
    core::TrainOptions opts;
    opts.resume = !fresh;
    opts.show_progress = !quiet;
    const core::RunSummary s = core::train(cfg, dir, opts);
    std::cout << "results: " << dir << "/summary.json, metrics: " << dir << "/metrics.csv\n";
    if (!s.metrics.empty()) std::cout << s.to_json();
    exit_code = kExitOk;
  });
}

}  // namespace mdqn::experiments
