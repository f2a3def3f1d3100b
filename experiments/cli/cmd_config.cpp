#include <iostream>

#include "core/experiment_config.h"
#include "experiments/cli/commands.h"
#include "experiments/sweep/sweep_spec.h"

namespace mdqn::experiments {

void add_config_command(CLI::App& app, int& exit_code) {
  auto* cfg = app.add_subcommand("config", "Inspect experiment configs");
  cfg->require_subcommand(1);
  auto* check = cfg->add_subcommand("check", "Validate an experiment or sweep config (includes and --set overrides applied); "
                                             "report every problem as file:line: key: message");
  static std::string file;
  static std::vector<std::string> overrides;
  static bool print = false;
  check->add_option("FILE", file, "experiment YAML file")->required();
  check->add_option("--set", overrides, "override a key, e.g. --set agent.lr=1e-4 (repeatable)");
  check->add_flag("--print", print, "print the fully resolved config as YAML");
  check->callback([&exit_code] {
    // A sweep file (top-level `sweep:`) is checked by planning it: every run's config is validated.
    const auto layers = config::load_config_layers(file);
    if (layers.back().node["sweep"]) {
      const SweepSpec spec = load_sweep(file, overrides);
      const auto runs = plan_sweep(spec);
      if (print) std::cout << sweep_yaml(spec);
      else std::cout << file << ": ok (sweep " << spec.name << ", " << runs.size() << " runs)\n";
      exit_code = kExitOk;
      return;
    }
    const core::ExperimentConfig c = core::load_experiment(file, overrides);
    if (print) std::cout << core::to_yaml(c);
    else std::cout << file << ": ok (" << c.env.id << ", model " << c.model.encoder << ", " << c.run.total_steps << " steps)\n";
    exit_code = kExitOk;
  });
  add_config_list_commands(*cfg, exit_code);
}

}  // namespace mdqn::experiments
