// `mdqn export RUN_DIR --out policy.pt`: self-contained TorchScript policy of a finished run.
#include <iostream>

#include "experiments/cli/commands.h"
#include "experiments/eval/export_run.h"

namespace mdqn::experiments {

void add_export_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand(
      "export", "Export a finished run's network as a TorchScript policy that loads with stock torch.jit.load "
                "(Python) or torch::jit::load (C++), plus OUT.check.pt with sample inputs and Q-values (docs/export.md)");
  static std::string run_dir, out = "policy.pt";
  cmd->add_option("RUN_DIR", run_dir, "run directory of mdqn train (config.yaml + model.pt)")->required();
  cmd->add_option("--out", out, "output TorchScript file (default policy.pt); the sidecar is OUT.check.pt");
  cmd->callback([&exit_code] {
    const models::ExportReport r = export_run(run_dir, out);
    std::cout << "wrote " << r.policy_path << " and " << r.check_path << " (exported vs native Q max abs diff "
              << r.max_abs_diff << ")\n";
    exit_code = kExitOk;
  });
}

}  // namespace mdqn::experiments
