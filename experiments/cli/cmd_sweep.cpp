#include <iostream>

#include "experiments/cli/commands.h"
#include "experiments/sweep/sweep_runner.h"

namespace mdqn::experiments {

void add_sweep_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("sweep", "Run a sweep (models x variants x clips x seeds) from a sweep YAML; "
                                          "complete runs are skipped, interrupted ones resume");
  static std::string file;
  static std::vector<std::string> overrides;
  static int jobs = 1;
  static bool dry_run = false;
  static std::string out;
  cmd->add_option("SWEEP", file, "sweep YAML (see experiments/configs/table*.yaml)")->required();
  cmd->add_option("--set", overrides, "override a key of every run, e.g. --set run.total_steps=2000");
  cmd->add_option("--jobs,-j", jobs, "runs in parallel (one process each; 1 thread per run is best on small machines)")
      ->check(CLI::Range(1, 1024));
  cmd->add_flag("--dry-run", dry_run, "print the planned runs and exit");
  cmd->add_option("--out", out, "output folder (default: the sweep's out_dir, else results/)");
  cmd->callback([&exit_code] {
    SweepSpec spec = load_sweep(file, overrides);
    if (!out.empty()) spec.out_dir = out;
    const auto runs = plan_sweep(spec);
    if (dry_run) {
      for (const auto& r : runs) std::cout << r.dir << "\n";
      std::cout << runs.size() << " runs\n";
      exit_code = kExitOk;
      return;
    }
    const SweepResult res = run_sweep(spec, runs, jobs, "/proc/self/exe");
    std::cout << "sweep " << spec.name << ": " << res.succeeded << " ran, " << res.skipped << " already complete, "
              << res.failed << " failed\nresults: " << sweep_dir(spec) << "/runs/*/summary.json; tables: mdqn table "
              << sweep_dir(spec) << "\n";
    for (const auto& f : res.failed_runs) std::cout << "failed: " << f << "\n";
    exit_code = res.failed ? kExitFailure : kExitOk;
  });
}

}  // namespace mdqn::experiments
