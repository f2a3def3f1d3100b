#pragma once
// TorchScript source text equivalent to a native QNetwork's forward, written with stock aten ops
// only (the Mamba scan is an explicit loop), so the exported file needs no mdqn library to run.
#include <map>
#include <string>

#include "models/q_network.h"

namespace mdqn::models {

/// The generated script and the parameter table it reads.
struct PolicySource {
  /// TorchScript `def`s (forward plus helpers) for torch::jit::Module::define.
  std::string code;
  /// Script attribute name -> native parameter name ("encoder_lstm_weight_ih_l0" ->
  /// "encoder.lstm.weight_ih_l0"); every tensor the code reads as self.<name>.
  std::map<std::string, std::string> parameters;
};

/// The parameters and buffers of a one-member network (native name -> tensor) in the layouts of an
/// ordinary single network, as the script's stock ops take them: the member axis dropped, and the
/// Mamba block's depthwise conv weight (C, K) as torch.conv1d's (C, 1, K). Throws
/// std::invalid_argument for a network of several members (export one with extract_member).
torch::OrderedDict<std::string, torch::Tensor> single_run_tensors(const QNetworkImpl& net);

/// Script attribute name of a native parameter or buffer name: dots become double underscores.
std::string script_name(const std::string& native_name);

/// Builds the script of `net` for its config, encoder kind and embedding. The script's forward
/// checks that obs_seq is (B, T, *obs_shape) (T <= sequence_length for the transformer) and raises
/// a RuntimeError naming the expected shape. Throws std::invalid_argument when a parameter the
/// config implies is missing from `net` (the native module and this generator disagree).
PolicySource policy_source(const QNetworkImpl& net);

}  // namespace mdqn::models
