// Generates the TorchScript of a QNetwork: one `def` per stage, parameters read as self.<name>.
// The ops mirror the native modules one for one (models/embedding.cpp, q_head.cpp, and each
// encoder kind's emitter in models/encoders/): change them together.
#include "models/export/torchscript_source.h"

#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "models/encoders/encoder_kind.h"
#include "models/export/script_writer.h"

namespace mdqn::models {

std::string script_float(double x) {
  std::ostringstream o;
  o << std::setprecision(17) << x;
  std::string s = o.str();
  // A literal without '.' or 'e' would be an int in TorchScript.
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

ScriptWriter::ScriptWriter(const QNetworkImpl& net) : tensors_(single_run_tensors(net)) {}

std::string ScriptWriter::p(const std::string& native) {
  if (!has(native)) throw std::invalid_argument("policy export: the network has no parameter '" + native + "'");
  return ref(native);
}

const torch::Tensor& ScriptWriter::tensor(const std::string& native) const {
  const torch::Tensor* t = tensors_.find(native);
  if (!t) throw std::invalid_argument("policy export: the network has no parameter '" + native + "'");
  return *t;
}

std::string ScriptWriter::ref(const std::string& native) {
  used_[script_name(native)] = native;
  return "self." + script_name(native);
}

namespace {


// Linear layers of a torch::nn::Sequential that alternates Linear and ReLU (indices 0, 2, 4, ...).
void emit_mlp(ScriptWriter& w, int indent, const std::string& prefix, size_t linears, bool relu_last,
              const std::string& var) {
  for (size_t i = 0; i < linears; ++i) {
    const std::string k = prefix + std::to_string(2 * i);
    const std::string lin = "torch.linear(" + var + ", " + w.p(k + ".weight") + ", " + w.opt(k + ".bias") + ")";
    w.line(indent, var + " = " + (i + 1 < linears || relu_last ? "torch.relu(" + lin + ")" : lin));
  }
}

void emit_embedding(ScriptWriter& w, const QNetworkImpl& net) {
  const auto& cfg = net.config();
  const auto& shape = net.obs_shape();
  w.line(0, "def embed(self, x: Tensor) -> Tensor:");
  w.line(1, "B = x.size(0)");
  w.line(1, "T = x.size(1)");
  const std::string pre = "encoder.embedding.net.";
  if (cfg.embedding.kind == "mlp") {
    w.line(1, "x = x.reshape([B, T, -1]).float()");
    emit_mlp(w, 1, pre, cfg.embedding.hidden.size() + 1, /*relu_last=*/true, "x");
    w.line(1, "return x");
  } else {
    const int64_t C = shape.size() == 3 ? shape[0] : 1;
    w.line(1, "x = x.reshape([B * T, " + std::to_string(C) + ", " + std::to_string(shape[shape.size() - 2]) + ", " +
                  std::to_string(shape.back()) + "]).float() * " + script_float(1.0 / 255.0));
    const int strides[3] = {4, 2, 1};
    for (int i = 0; i < 3; ++i) {
      const std::string k = pre + std::to_string(2 * i);
      w.line(1, "x = torch.relu(torch.conv2d(x, " + w.p(k + ".weight") + ", " + w.opt(k + ".bias") + ", [" +
                    std::to_string(strides[i]) + ", " + std::to_string(strides[i]) + "]))");
    }
    w.line(1, "x = torch.relu(torch.linear(torch.flatten(x, 1), " + w.p(pre + "7.weight") + ", " + w.opt(pre + "7.bias") + "))");
    w.line(1, "return x.view([B, T, " + std::to_string(cfg.d_model) + "])");
  }
}

void emit_head(ScriptWriter& w, const QNetworkImpl& net) {
  const auto& cfg = net.config();
  const size_t linears = cfg.head_hidden.size() + 1;
  w.line(0, "def head(self, z: Tensor) -> Tensor:");
  w.line(1, "q = z");
  emit_mlp(w, 1, "head.q.", linears, false, "q");
  if (!cfg.dueling) {
    w.line(1, "return q");
    return;
  }
  w.line(1, "v = z");
  emit_mlp(w, 1, "head.value.", linears, false, "v");
  w.line(1, "return v + q - q.mean(1, keepdim=True)");
}

void emit_forward(ScriptWriter& w, const QNetworkImpl& net) {
  const auto& shape = net.obs_shape();
  const EncoderKind& kind = encoder_kind(net.config().encoder);
  const bool bounded = kind.bounded_sequence;
  const int64_t T = net.sequence_length();
  std::string cond = "obs_seq.dim() != " + std::to_string(shape.size() + 2) + " or obs_seq.size(1) < 1";
  if (bounded) cond += " or obs_seq.size(1) > " + std::to_string(T);
  std::string expect = "(B, T";
  for (size_t i = 0; i < shape.size(); ++i) {
    cond += " or obs_seq.size(" + std::to_string(i + 2) + ") != " + std::to_string(shape[i]);
    expect += ", " + std::to_string(shape[i]);
  }
  expect += ") with T = " + std::to_string(T) + " (the trained window; " +
            (bounded ? "1 <= T <= " + std::to_string(T) : "any T >= 1") + ")";
  w.line(0, "def forward(self, obs_seq: Tensor) -> Tensor:");
  // An assert, not `raise RuntimeError`: LibTorch's native resolver knows no Python exception types.
  w.line(1, "assert not (" + cond + "), \"mdqn policy: obs_seq must have shape " + expect + ", got \" + str(obs_seq.shape)");
  if (!kind.emit_torchscript) {
    // A kind without an encode stage (the plain DQN) embeds only the last observation.
    w.line(1, "e = self.embed(obs_seq.narrow(1, obs_seq.size(1) - 1, 1))");
    w.line(1, "return self.head(e.select(1, 0))");
  } else {
    w.line(1, "return self.head(self.encode(self.embed(obs_seq)))");
  }
}

}  // namespace

torch::OrderedDict<std::string, torch::Tensor> single_run_tensors(const QNetworkImpl& net) {
  if (net.members() != 1)
    throw std::invalid_argument("policy export: the network holds " + std::to_string(net.members()) +
                                " population members; export one of them (models::extract_member)");
  torch::OrderedDict<std::string, torch::Tensor> out;
  auto add = [&](const torch::OrderedDict<std::string, torch::Tensor>& items) {
    for (const auto& item : items) {
      torch::Tensor t = item.value().select(0, 0);
      const std::string& k = item.key();
      const std::string conv = "conv1d.weight";
      if (t.dim() == 2 && k.size() >= conv.size() && k.compare(k.size() - conv.size(), conv.size(), conv) == 0)
        t = t.unsqueeze(1);
      out.insert(k, t);
    }
  };
  add(net.named_parameters(true));
  add(net.named_buffers(true));
  return out;
}

std::string script_name(const std::string& native_name) {
  std::string out;
  for (char c : native_name) out += c == '.' ? std::string("__") : std::string(1, c);
  return out;
}

PolicySource policy_source(const QNetworkImpl& net) {
  ScriptWriter w(net);
  const EncoderKind& kind = encoder_kind(net.config().encoder);
  emit_embedding(w, net);
  if (kind.emit_torchscript) kind.emit_torchscript(w, net);
  emit_head(w, net);
  emit_forward(w, net);
  return w.finish();
}

}  // namespace mdqn::models
