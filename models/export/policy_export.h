#pragma once
// Self-contained TorchScript policies: a torch::jit::Module holding a copy
// of a QNetwork's weights and a generated script of its forward, saved with JSON metadata in the
// archive's extra files plus a sidecar of sample inputs and native Q-values (<file>.check.pt).
#include <torch/script.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "models/q_network.h"

namespace mdqn::models {

/// Name of the metadata entry in the archive's extra files (torch.jit.load(..., _extra_files=)).
inline constexpr const char* kPolicyMetadataFile = "mdqn_policy.json";

/// What a deployment needs to know beyond the network (filled by the caller, e.g. `mdqn export`).
struct PolicyInfo {
  std::string env_id;                            ///< "highway-fast-v0"
  std::map<std::string, std::string> env_options; ///< upstream-named env options the run used
  std::vector<std::string> action_names;         ///< index = action id; empty = "0", "1", ...
  std::string mdqn_version;                      ///< e.g. "0.1.0"
};

/// Sample batch written to the sidecar and used to verify the export.
struct ExportOptions {
  int64_t check_batch = 4;  ///< B of the sample inputs, >= 1
  uint64_t seed = 0;        ///< generator of the sample inputs
  double tolerance = 1e-4;  ///< export fails when exported and native Q differ by more (float32)
};

/// Result of export_policy.
struct ExportReport {
  std::string policy_path, check_path;
  double max_abs_diff = 0.0;  ///< exported (reloaded from disk) vs native Q on the sample batch
};

/// The TorchScript module of `net` (weights copied, eval semantics): forward(obs_seq (B, T, *obs))
/// -> (B, num_actions) float32. Throws std::invalid_argument when the script cannot be built.
torch::jit::Module build_policy_module(const QNetworkImpl& net);

/// The metadata JSON: format, env id and options, obs_shape, sequence_length, num_actions,
/// action_names, model (encoder, embedding, d_model, dueling), input/preprocessing notes, versions.
std::string policy_metadata_json(const QNetworkImpl& net, const PolicyInfo& info);

/// Writes `path` (TorchScript with metadata) and `path + ".check.pt"` ({"obs_seq": (B, T, *obs),
/// "q_values": (B, A)} loadable with Python's torch.load), after checking that the file reloaded
/// with torch::jit::load reproduces the native Q-values within options.tolerance (else
/// std::runtime_error with the difference).
ExportReport export_policy(QNetworkImpl& net, const PolicyInfo& info, const std::string& path,
                           const ExportOptions& options = {});

/// Sample observation sequences for `net`: N(0, 1) for MLP embeddings, uniform 0..255 for pixels.
torch::Tensor sample_observations(const QNetworkImpl& net, int64_t batch, int64_t T, uint64_t seed);

/// Reads the metadata JSON text of an exported policy (throws std::runtime_error naming the file
/// when it is not a policy written by export_policy).
std::string read_policy_metadata(const std::string& path);

}  // namespace mdqn::models
