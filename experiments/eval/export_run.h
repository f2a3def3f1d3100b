#pragma once
// `mdqn export`: a finished run directory (config.yaml + model.pt) -> self-contained TorchScript
// policy with metadata and a check sidecar (models/export/policy_export.h).
#include <string>

#include "models/export/policy_export.h"

namespace mdqn::experiments {

/// Loads RUN_DIR/config.yaml and RUN_DIR/model.pt, rebuilds the QNetwork for the run's env and
/// writes `out_path` and `out_path + ".check.pt"`. Throws std::invalid_argument when the run
/// directory lacks either file, and whatever export_policy throws.
models::ExportReport export_run(const std::string& run_dir, const std::string& out_path);

}  // namespace mdqn::experiments
