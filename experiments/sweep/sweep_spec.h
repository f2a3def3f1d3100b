#pragma once
// A sweep: one base experiment expanded over models x variants x clips x seeds (the paper's tables
// are 4 models x 3 clips x 5 seeds per env). Each run is the base config plus --set-style overrides.
#include <cstdint>
#include <string>
#include <vector>

#include "core/agent_config.h"
#include "core/run_labels.h"

namespace mdqn::experiments {

struct SweepSpec {
  std::string file;                   ///< the sweep YAML itself
  std::string name;                   ///< output folder name under out_dir
  std::string base;                   ///< base experiment YAML (relative to the sweep file)
  std::string out_dir = "results";
  std::vector<std::string> models = {"mamba", "lstm", "transformer", "dqn"};
  std::vector<std::string> variants = {core::kFullVariant};
  std::vector<double> clips = {0.1, 0.5, 1.0};
  std::vector<int64_t> seeds = {0, 1, 2, 3, 4};
  std::vector<std::string> overrides; ///< applied to every run, before the grid's own
  /// Fixed-policy rows beside the learned ones: "random" (one run per seed) and "constant" (one run
  /// per action and seed; a reader must see what a trivial policy scores).
  std::vector<std::string> baselines;
  std::string reference_model = "mamba";
  double reference_clip = 0.5;
  std::string reference_variant = core::kFullVariant;
};

/// One expanded run.
struct PlannedRun {
  std::string name;                   ///< <env>__<model>__<variant>__clip<c>__seed<s>
  std::string dir;                    ///< <out_dir>/<sweep>/runs/<name>
  std::vector<std::string> overrides; ///< on top of the base config
  core::ExperimentConfig config;      ///< fully resolved
};

/// Reads and validates a sweep YAML (top-level key `sweep:`); every problem reported with file:line.
SweepSpec load_sweep(const std::string& file, const std::vector<std::string>& extra_overrides = {});

/// Expands the grid in a fixed order (model, variant, clip, seed); every run's config is validated.
std::vector<PlannedRun> plan_sweep(const SweepSpec& spec);

/// The sweep's output folder: <out_dir>/<name>.
std::string sweep_dir(const SweepSpec& spec);

/// The resolved sweep spec as YAML (written to <sweep>/sweep.yaml; `mdqn table` reads `reference`).
std::string sweep_yaml(const SweepSpec& spec);

}  // namespace mdqn::experiments
