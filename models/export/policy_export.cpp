// Building, verifying and saving TorchScript policies; metadata JSON and the check sidecar.
#include "models/export/policy_export.h"

#include <ATen/CPUGeneratorImpl.h>
#include <torch/version.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "models/export/torchscript_source.h"
#include "util/json_text.h"

namespace mdqn::models {

using util::json_string;

namespace {

std::string int_array(const std::vector<int64_t>& v) {
  std::string out = "[";
  for (size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + std::to_string(v[i]);
  return out + "]";
}

// Restores the module's training flag on scope exit (the native net may be mid-training).
struct EvalScope {
  explicit EvalScope(torch::nn::Module& m) : m_(m), was_training_(m.is_training()) { m_.eval(); }
  ~EvalScope() { m_.train(was_training_); }
  torch::nn::Module& m_;
  bool was_training_;
};

}  // namespace

torch::jit::Module build_policy_module(const QNetworkImpl& net) {
  const PolicySource src = policy_source(net);
  torch::jit::Module module("MdqnPolicy");
  const auto tensors = single_run_tensors(net);
  torch::NoGradGuard no_grad;
  for (const auto& [script, native] : src.parameters) {
    const torch::Tensor* t = tensors.find(native);
    // policy_source only names tensors it found, so this is an internal inconsistency.
    TORCH_INTERNAL_ASSERT(t != nullptr, "policy export: lost parameter ", native);
    module.register_parameter(script, t->detach().to(torch::kCPU).clone(), /*is_buffer=*/false);
  }
  try {
    module.define(src.code);
  } catch (const c10::Error& e) {
    throw std::invalid_argument(std::string("policy export: the generated TorchScript does not compile:\n") +
                                e.what_without_backtrace() + "\n--- script ---\n" + src.code);
  }
  module.eval();
  return module;
}

std::string policy_metadata_json(const QNetworkImpl& net, const PolicyInfo& info) {
  const auto& cfg = net.config();
  std::ostringstream o;
  o << "{\n  \"format\": \"mdqn-policy/1\",\n  \"env_id\": " << json_string(info.env_id) << ",\n  \"env_options\": {";
  size_t k = 0;
  for (const auto& [key, value] : info.env_options)
    o << (k++ ? ", " : "") << json_string(key) << ": " << json_string(value);
  o << "},\n  \"obs_shape\": " << int_array(net.obs_shape()) << ",\n  \"sequence_length\": " << net.sequence_length()
    << ",\n  \"num_actions\": " << net.num_actions() << ",\n  \"action_names\": [";
  for (int64_t a = 0; a < net.num_actions(); ++a) {
    const std::string name = static_cast<size_t>(a) < info.action_names.size() ? info.action_names[a] : std::to_string(a);
    o << (a ? ", " : "") << json_string(name);
  }
  o << "],\n  \"model\": {\"encoder\": " << json_string(cfg.encoder)
    << ", \"embedding\": " << json_string(cfg.embedding.kind)
    << ", \"d_model\": " << cfg.d_model << ", \"dueling\": " << (cfg.dueling ? "true" : "false") << "},\n"
    << "  \"input\": {\"dtype\": \"float32\", \"layout\": \"(B, T, *obs_shape), oldest observation first\"},\n"
    << "  \"preprocessing\": " << json_string(
           "observations exactly as the mdqn env returns them (float32, upstream units; pixel envs: their own "
           "frame preprocessing, set by env_options) and no scaling beyond the network's own (nature_cnn divides by "
           "255). The window holds the last T observations; at an episode start it is filled by repeating the first "
           "observation. Greedy action = argmax of the Q-values.")
    << ",\n  \"output\": \"Q-values (B, num_actions)\",\n  \"mdqn_version\": " << json_string(info.mdqn_version)
    << ",\n  \"libtorch_version\": " << json_string(TORCH_VERSION) << "\n}\n";
  return o.str();
}

torch::Tensor sample_observations(const QNetworkImpl& net, int64_t batch, int64_t T, uint64_t seed) {
  std::vector<int64_t> sizes = {batch, T};
  sizes.insert(sizes.end(), net.obs_shape().begin(), net.obs_shape().end());
  at::Generator gen = at::detail::createCPUGenerator(seed);
  if (net.config().embedding.kind == "nature_cnn")
    return torch::randint(0, 256, sizes, gen, torch::TensorOptions().dtype(torch::kFloat32));
  return torch::randn(sizes, gen, torch::TensorOptions().dtype(torch::kFloat32));
}

ExportReport export_policy(QNetworkImpl& net, const PolicyInfo& info, const std::string& path,
                           const ExportOptions& options) {
  if (options.check_batch < 1)
    throw std::invalid_argument("export_policy: check_batch must be >= 1, got " + std::to_string(options.check_batch));
  if (path.empty()) throw std::invalid_argument("export_policy: output path must not be empty");
  torch::jit::Module module = build_policy_module(net);
  torch::jit::ExtraFilesMap extra{{kPolicyMetadataFile, policy_metadata_json(net, info)}};
  module.save(path, extra);

  ExportReport report{path, path + ".check.pt", 0.0};
  const torch::Tensor obs = sample_observations(net, options.check_batch, net.sequence_length(), options.seed);
  torch::Tensor native;
  {
    EvalScope eval(net);
    torch::NoGradGuard no_grad;
    const auto device = net.parameters().empty() ? torch::Device(torch::kCPU) : net.parameters().front().device();
    native = net.forward(obs.to(device)).to(torch::kCPU).contiguous();
  }
  // Verify what a user will load, not the in-memory module.
  torch::jit::Module loaded = torch::jit::load(path);
  torch::NoGradGuard no_grad;
  const torch::Tensor exported = loaded.forward({obs}).toTensor();
  report.max_abs_diff = (exported - native).abs().max().item<double>();
  if (!(report.max_abs_diff <= options.tolerance)) {
    std::remove(path.c_str());
    std::ostringstream msg;
    msg << "export_policy: the exported policy's Q-values differ from the native network's by " << report.max_abs_diff
        << " (tolerance " << options.tolerance << "); nothing was written";
    throw std::runtime_error(msg.str());
  }
  c10::Dict<std::string, torch::Tensor> check;
  check.insert("obs_seq", obs);
  check.insert("q_values", native);
  const std::vector<char> bytes = torch::pickle_save(check);
  std::ofstream f(report.check_path, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!f) throw std::runtime_error("export_policy: cannot write " + report.check_path);
  return report;
}

std::string read_policy_metadata(const std::string& path) {
  torch::jit::ExtraFilesMap extra{{kPolicyMetadataFile, ""}};
  try {
    torch::jit::load(path, torch::kCPU, extra);
  } catch (const c10::Error& e) {
    throw std::runtime_error("cannot load policy '" + path + "': " + e.what_without_backtrace());
  }
  if (extra[kPolicyMetadataFile].empty())
    throw std::runtime_error("policy '" + path + "' has no " + std::string(kPolicyMetadataFile) +
                             " (not written by mdqn export)");
  return extra[kPolicyMetadataFile];
}

}  // namespace mdqn::models
