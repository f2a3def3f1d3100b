#pragma once
// The TorchScript text builder that policy export and each encoder kind's emitter write into:
// `def` lines, and parameters read as self.<name> from the one-member network's tensors.
#include <map>
#include <sstream>
#include <string>

#include "models/export/torchscript_source.h"

namespace mdqn::models {

/// A double as a TorchScript float literal, exact to the last bit.
std::string script_float(double x);

class ScriptWriter {
 public:
  explicit ScriptWriter(const QNetworkImpl& net);

  void line(int indent, const std::string& text) { code_ << std::string(4 * indent, ' ') << text << "\n"; }
  /// "self.<name>" of a tensor that must exist (else std::invalid_argument naming it).
  std::string p(const std::string& native);
  /// "self.<name>", or "None" when the module has no such tensor (a Linear built with bias=false).
  std::string opt(const std::string& native) { return has(native) ? ref(native) : "None"; }
  bool has(const std::string& native) const { return tensors_.find(native) != nullptr; }
  const torch::Tensor& tensor(const std::string& native) const;

  PolicySource finish() { return {code_.str(), std::move(used_)}; }

 private:
  std::string ref(const std::string& native);

  torch::OrderedDict<std::string, torch::Tensor> tensors_;
  std::ostringstream code_;
  std::map<std::string, std::string> used_;
};

}  // namespace mdqn::models
