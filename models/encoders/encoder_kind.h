#pragma once
// The encoder registry. Each temporal-encoder kind registers, in its own file next to its code, its
// name, display name, options type, factory and TorchScript emitter; config decoding, sweeps,
// tables, plots, benchmarks and tests all take their lists from here. Adding a kind is one file
// (models/encoders/<kind>.{h,cpp}) and one line of models/encoders/kinds.def.
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "models/encoders/encoder_options.h"

namespace mdqn::models {

class EncoderImpl;
class QNetworkImpl;
class ScriptWriter;

struct EncoderKind {
  std::string name;          ///< model.encoder's value and the options section's key: "mamba"
  std::string display_name;  ///< in tables and plots: "Mamba-DQN"
  std::string summary;       ///< one line for --help and the docs
  std::string plot_color;    ///< its fixed colour in every figure (a matplotlib name): "tab:red"
  /// The defaults of its options section; empty for a kind without options (dqn).
  std::function<EncoderOptions()> default_options;
  /// Builds the encoder for `members` stacked population members.
  std::function<std::shared_ptr<EncoderImpl>(const QNetworkConfig& cfg, const std::vector<int64_t>& obs_shape,
                                             int64_t sequence_length, int64_t members)>
      make;
  /// Writes the TorchScript `def encode(self, e: Tensor) -> Tensor` (and its helpers) of `net`;
  /// empty for a kind that reads only the last step's embedding (no encode stage).
  std::function<void(ScriptWriter& w, const QNetworkImpl& net)> emit_torchscript;
  /// true: accepts at most the trained sequence length (a positional table); false: any T >= 1.
  bool bounded_sequence = false;
};

/// Every registered kind, in the order tables and plots list them (kinds.def).
const std::vector<EncoderKind>& encoder_kinds();
/// The kind called `name`; throws std::invalid_argument listing the registered names.
const EncoderKind& encoder_kind(const std::string& name);
/// The registered names, in table order.
std::vector<std::string> encoder_names();

}  // namespace mdqn::models
