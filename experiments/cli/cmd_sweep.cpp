#include <filesystem>
#include <iostream>
#include <stdexcept>

#include "experiments/cli/commands.h"
#include "experiments/sweep/populations.h"
#include "experiments/sweep/sweep_plan.h"
#include "experiments/sweep/sweep_runner.h"

namespace mdqn::experiments {

void add_sweep_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("sweep", "Run a sweep (models x variants x clips x seeds) from a sweep YAML; "
                                          "complete runs are skipped, interrupted ones resume");
  static std::string file;
  static std::vector<std::string> overrides;
  static int jobs = 1;
  static std::string population = "auto";
  static bool dry_run = false;
  static std::string out, plan_out, plan_in;
  cmd->add_option("SWEEP", file, "sweep YAML (see experiments/configs/table*.yaml)");
  cmd->add_option("--set", overrides, "override a key of every run, e.g. --set run.total_steps=2000");
  cmd->add_option("--jobs,-j", jobs,
                  "processes in parallel (one per population, or per run with --population 1; each uses run.threads "
                  "threads)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--population", population,
                  "auto | N | 1: train compatible runs (same env, model, storage and step budget; seeds, clips and "
                  "samplers may differ) in lockstep as populations of at most N runs per process; auto: no limit on "
                  "CUDA, and on the CPU populations of plain DQN and baseline runs only (what measured faster on 2 "
                  "cores); 1: every run in its own process (docs/population.md)")
      ->capture_default_str();
  cmd->add_flag("--dry-run", dry_run, "print the planned runs and exit");
  cmd->add_option("--out", out, "output folder (default: the sweep's out_dir, else results/)");
  auto* plan_opt = cmd->add_option("--plan", plan_out,
                                   "write the expanded run list (names, resolved configs, absolute run folders, "
                                   "num_cpus/num_gpus) to this JSON file and exit without running anything; "
                                   "scripts/ray_sweep.py runs it on a Ray cluster (docs/distributed.md)");
  cmd->add_option("--from-plan", plan_in, "run the runs of a plan file written by --plan (instead of SWEEP)")
      ->excludes(plan_opt);
  cmd->callback([&exit_code] {
    if (file.empty() == plan_in.empty())
      throw std::invalid_argument(plan_in.empty() ? "sweep: expected a SWEEP YAML or --from-plan PLAN.json"
                                                  : "sweep: expected either SWEEP or --from-plan, not both");
    if (!plan_in.empty() && (!overrides.empty() || !out.empty()))
      throw std::invalid_argument("sweep: --set and --out change the plan; give them when writing it (--plan)");
    const int64_t max_population = parse_population_flag(population);
    SweepPlan plan;
    if (plan_in.empty()) {
      SweepSpec spec = load_sweep(file, overrides);
      if (!out.empty()) spec.out_dir = out;
      plan = make_plan(spec, plan_sweep(spec), max_population);
    } else {
      plan = read_plan(plan_in);
    }
    if (dry_run) {
      for (const auto& r : plan.runs) std::cout << r.dir << "\n";
      std::vector<size_t> todo;
      for (size_t i = 0; i < plan.runs.size(); ++i)
        if (!std::filesystem::exists(std::filesystem::path(plan.runs[i].dir) / "summary.json")) todo.push_back(i);
      const auto groups = group_populations(plan, todo, max_population);
      std::cout << plan.runs.size() << " runs, " << plan.runs.size() - todo.size() << " complete; the rest in "
                << groups.size() << " process(es) (--population " << population << "):\n";
      for (const auto& g : groups) {
        std::cout << "  " << g.size() << (g.size() == 1 ? " run: " : " runs: ") << plan.runs[g.front()].name;
        if (g.size() > 1) std::cout << " ... " << plan.runs[g.back()].name;
        std::cout << "\n";
      }
      exit_code = kExitOk;
      return;
    }
    if (!plan_out.empty()) {
      write_plan(plan_out, plan);
      std::cout << "plan: " << plan_out << " (" << plan.runs.size() << " runs of sweep " << plan.sweep << " in "
                << plan.sweep_dir << ")\n";
      exit_code = kExitOk;
      return;
    }
    const SweepResult res = run_sweep(plan, jobs, "/proc/self/exe", max_population);
    std::cout << "sweep " << plan.sweep << ": " << res.succeeded << " ran, " << res.skipped << " already complete, "
              << res.failed << " failed\nresults: " << plan.sweep_dir << "/runs/*/summary.json; tables: mdqn table "
              << plan.sweep_dir << "\n";
    for (const auto& f : res.failed_runs) std::cout << "failed: " << f << "\n";
    exit_code = res.failed ? kExitFailure : kExitOk;
  });
}

}  // namespace mdqn::experiments
