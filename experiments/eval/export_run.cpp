// Export of a trained run: the run's resolved config rebuilds the network model.pt was saved from.
#include "experiments/eval/export_run.h"

#include <filesystem>
#include <stdexcept>

#include "core/experiment_config.h"
#include "envs/registry.h"

namespace mdqn::experiments {

models::ExportReport export_run(const std::string& run_dir, const std::string& out_path) {
  namespace fs = std::filesystem;
  const fs::path dir(run_dir), config = dir / "config.yaml", weights = dir / "model.pt";
  if (!fs::exists(config))
    throw std::invalid_argument("export: RUN_DIR '" + run_dir + "' has no config.yaml (expected a run directory of mdqn train)");
  if (!fs::exists(weights))
    throw std::invalid_argument("export: RUN_DIR '" + run_dir +
                                "' has no model.pt (the run is not finished: model.pt is written at its end)");
  const core::ExperimentConfig cfg = core::load_experiment(config.string());
  const auto env = envs::make(cfg.env.id, cfg.env.options);
  models::QNetwork net(cfg.model, env->observation_shape(), env->num_actions(), cfg.agent.sequence_length);
  torch::load(net, weights.string());
  models::PolicyInfo info;
  info.env_id = cfg.env.id;
  info.env_options = cfg.env.options;
  info.action_names = env->action_names();
  info.mdqn_version = MDQN_VERSION;
  return models::export_policy(*net, info, out_path);
}

}  // namespace mdqn::experiments
