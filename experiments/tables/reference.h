#pragma once
// The reference row of a result table (the row every t-test compares against): a model, a clip and
// a variant, given as `--reference mamba:0.5[:variant]` or as `reference:` in <sweep>/sweep.yaml.
#include <optional>
#include <string>

#include "core/run_labels.h"

namespace mdqn::experiments {

/// Which cell is the reference: model + clip, and the variant (default "full").
struct ReferenceSpec {
  std::string model;
  double clip = 0;
  std::string variant = core::kFullVariant;
  std::string to_string() const;  ///< "mamba:0.5:full"
};

/// Parses "MODEL:CLIP" or "MODEL:CLIP:VARIANT"; throws std::invalid_argument naming the expected
/// form and the text given.
ReferenceSpec parse_reference(const std::string& text);

/// Reads the `reference:` entry of a sweep.yaml (under `sweep:` as `mdqn sweep` writes it, or at the
/// top level): either a string "mamba:0.5[:full]" or a map {model: mamba, clip: 0.5, variant: full}.
/// Returns nullopt when the file or the key is absent; throws std::invalid_argument naming the file
/// and line for a malformed entry.
std::optional<ReferenceSpec> read_sweep_reference(const std::string& sweep_yaml_path);

/// Whether two clip values denote the same sweep cell (equal up to printing round-off).
bool same_clip(double a, double b);

}  // namespace mdqn::experiments
