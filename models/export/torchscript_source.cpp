// Generates the TorchScript of a QNetwork: one `def` per stage, parameters read as self.<name>.
// The ops mirror the native modules one for one (models/embedding.cpp, encoder.cpp,
// transformer_encoder.cpp, mamba_block.cpp, q_head.cpp): change them together.
#include "models/export/torchscript_source.h"

#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace mdqn::models {
namespace {

std::string num(double x) {
  std::ostringstream o;
  o << std::setprecision(17) << x;
  std::string s = o.str();
  // A literal without '.' or 'e' would be an int in TorchScript.
  if (s.find_first_of(".en") == std::string::npos) s += ".0";
  return s;
}

class ScriptWriter {
 public:
  explicit ScriptWriter(const QNetworkImpl& net) : tensors_(single_run_tensors(net)) {}

  void line(int indent, const std::string& text) { code_ << std::string(4 * indent, ' ') << text << "\n"; }

  /// "self.<name>" of a tensor that must exist.
  std::string p(const std::string& native) {
    if (!find(native)) throw std::invalid_argument("policy export: the network has no parameter '" + native + "'");
    return ref(native);
  }
  /// "self.<name>", or "None" when the module has no such tensor (a Linear built with bias=false).
  std::string opt(const std::string& native) { return find(native) ? ref(native) : "None"; }
  bool has(const std::string& native) const { return find(native) != nullptr; }
  const torch::Tensor& tensor(const std::string& native) const {
    const torch::Tensor* t = find(native);
    if (!t) throw std::invalid_argument("policy export: the network has no parameter '" + native + "'");
    return *t;
  }

  PolicySource finish() { return {code_.str(), std::move(used_)}; }

 private:
  const torch::Tensor* find(const std::string& native) const { return tensors_.find(native); }
  std::string ref(const std::string& native) {
    used_[script_name(native)] = native;
    return "self." + script_name(native);
  }

  torch::OrderedDict<std::string, torch::Tensor> tensors_;
  std::ostringstream code_;
  std::map<std::string, std::string> used_;
};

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
                  std::to_string(shape.back()) + "]).float() * " + num(1.0 / 255.0));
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

void emit_lstm(ScriptWriter& w, const QNetworkImpl& net) {
  const auto& cfg = net.config();
  const int64_t layers = cfg.lstm.num_layers;
  const int64_t hidden = w.tensor("encoder.lstm.weight_hh_l0").size(1);
  std::string weights;
  for (int64_t l = 0; l < layers; ++l)
    for (const char* k : {"weight_ih_l", "weight_hh_l", "bias_ih_l", "bias_hh_l"})
      weights += (weights.empty() ? "" : ", ") + w.p("encoder.lstm." + std::string(k) + std::to_string(l));
  w.line(0, "def encode(self, e: Tensor) -> Tensor:");
  w.line(1, "h0 = torch.zeros([" + std::to_string(layers) + ", e.size(0), " + std::to_string(hidden) +
                "], dtype=e.dtype, device=e.device)");
  // Zero initial state, batch_first, eval mode: the arguments LibTorch's nn::LSTM passes to aten::lstm.
  w.line(1, "out = torch.lstm(e, [h0, h0], [" + weights + "], True, " + std::to_string(layers) +
                ", 0.0, False, False, True)[0]");
  w.line(1, "last = out.select(1, out.size(1) - 1)");
  if (w.has("encoder.proj.weight"))
    w.line(1, "last = torch.linear(last, " + w.p("encoder.proj.weight") + ", " + w.opt("encoder.proj.bias") + ")");
  w.line(1, "return last");
}

void emit_transformer(ScriptWriter& w, const QNetworkImpl& net) {
  const auto& cfg = net.config();
  const int64_t d = cfg.d_model, H = cfg.transformer.n_heads, hd = d / H;
  const std::string ds = std::to_string(d);
  for (int64_t i = 0; i < cfg.transformer.n_layers; ++i) {
    const std::string L = "encoder.layer" + std::to_string(i) + ".";
    auto ln = [&](const std::string& which, const std::string& v) {
      return "torch.layer_norm(" + v + ", [" + ds + "], " + w.p(L + which + ".weight") + ", " + w.p(L + which + ".bias") +
             ", 1.0000000000000001e-05)";
    };
    w.line(0, "def attn" + std::to_string(i) + "(self, x: Tensor) -> Tensor:");
    w.line(1, "B = x.size(0)");
    w.line(1, "T = x.size(1)");
    w.line(1, "qkv = torch.linear(x, " + w.p(L + "attn.qkv.weight") + ", " + w.opt(L + "attn.qkv.bias") + ").view([B, T, 3, " +
                  std::to_string(H) + ", " + std::to_string(hd) + "]).permute([2, 0, 3, 1, 4])");
    w.line(1, "scores = torch.matmul(qkv[0], qkv[1].transpose(-2, -1)) * " + num(1.0 / std::sqrt(static_cast<double>(hd))));
    // torch.bool is not a value for the native resolver: build the mask by comparison.
    w.line(1, "future = torch.ones([T, T], dtype=x.dtype, device=x.device).triu(1) > 0.5");
    w.line(1, "scores = scores.masked_fill(future, float('-inf'))");
    w.line(1, "ctx = torch.matmul(torch.softmax(scores, -1), qkv[2])");
    w.line(1, "return torch.linear(ctx.transpose(1, 2).reshape([B, T, " + ds + "]), " + w.p(L + "attn.out.weight") + ", " +
                  w.opt(L + "attn.out.bias") + ")");
    w.line(0, "def ffn" + std::to_string(i) + "(self, x: Tensor) -> Tensor:");
    w.line(1, "x = torch.relu(torch.linear(x, " + w.p(L + "ffn.0.weight") + ", " + w.opt(L + "ffn.0.bias") + "))");
    w.line(1, "return torch.linear(x, " + w.p(L + "ffn.2.weight") + ", " + w.opt(L + "ffn.2.bias") + ")");
    w.line(0, "def layer" + std::to_string(i) + "(self, x: Tensor) -> Tensor:");
    const std::string a = "self.attn" + std::to_string(i), f = "self.ffn" + std::to_string(i);
    if (cfg.transformer.pre_ln) {
      w.line(1, "h = x + torch.relu(" + a + "(" + ln("ln1", "x") + "))");
      w.line(1, "return h + torch.relu(" + f + "(" + ln("ln2", "h") + "))");
    } else {
      w.line(1, "h = " + ln("ln1", "x + torch.relu(" + a + "(x))"));
      w.line(1, "return " + ln("ln2", "h + torch.relu(" + f + "(h))"));
    }
  }
  w.line(0, "def encode(self, e: Tensor) -> Tensor:");
  w.line(1, "T = e.size(1)");
  w.line(1, "x = e + " + w.p("encoder.pos_emb") + ".narrow(0, 0, T)");
  for (int64_t i = 0; i < cfg.transformer.n_layers; ++i) w.line(1, "x = self.layer" + std::to_string(i) + "(x)");
  w.line(1, "return x.select(1, T - 1)");
}

void emit_mamba_block(ScriptWriter& w, int64_t i) {
  const std::string P = "encoder.block" + std::to_string(i) + ".";
  const int64_t Di = w.tensor(P + "in_proj.weight").size(0) / 2;
  const int64_t K = w.tensor(P + "conv1d.weight").size(2);
  const int64_t R = w.tensor(P + "dt_proj.weight").size(1);
  const int64_t N = w.tensor(P + "A_log").size(1);
  const std::string di = std::to_string(Di), r = std::to_string(R), n = std::to_string(N);
  w.line(0, "def block" + std::to_string(i) + "(self, x: Tensor) -> Tensor:");
  w.line(1, "L = x.size(1)");
  w.line(1, "xz = torch.linear(x, " + w.p(P + "in_proj.weight") + ", " + w.opt(P + "in_proj.bias") + ")");
  w.line(1, "xs = xz.narrow(2, 0, " + di + ").transpose(1, 2)");
  w.line(1, "z = xz.narrow(2, " + di + ", " + di + ").transpose(1, 2)");
  // Depthwise causal conv: pad K - 1 on both sides and keep the first L outputs.
  w.line(1, "u = torch.silu(torch.conv1d(xs, " + w.p(P + "conv1d.weight") + ", " + w.opt(P + "conv1d.bias") + ", [1], [" +
                std::to_string(K - 1) + "], [1], " + di + ").narrow(2, 0, L))");
  w.line(1, "x_dbl = torch.linear(u.transpose(1, 2), " + w.p(P + "x_proj.weight") + ", " + w.opt(P + "x_proj.bias") + ")");
  w.line(1, "Bm = x_dbl.narrow(2, " + r + ", " + n + ")");
  w.line(1, "Cm = x_dbl.narrow(2, " + std::to_string(R + N) + ", " + n + ")");
  w.line(1, "delta = torch.softplus(torch.linear(x_dbl.narrow(2, 0, " + r + "), " + w.p(P + "dt_proj.weight") + ", " +
                w.p(P + "dt_proj.bias") + ")).transpose(1, 2)");
  // Selective scan (mamba-ssm's selective_scan_ref): h_t = exp(delta_t A) h_{t-1} + delta_t B_t u_t,
  // y_t = C_t . h_t + D u_t, gated by SiLU(z); sequential over L with ordinary ops.
  w.line(1, "dA = torch.exp(delta.unsqueeze(-1) * -torch.exp(" + w.p(P + "A_log") + ").unsqueeze(1))");
  w.line(1, "dBu = (delta * u).unsqueeze(-1) * Bm.unsqueeze(1)");
  w.line(1, "h = torch.zeros([x.size(0), " + di + ", " + n + "], dtype=x.dtype, device=x.device)");
  w.line(1, "ys: List[Tensor] = []");
  w.line(1, "for t in range(L):");
  w.line(2, "h = dA.select(2, t) * h + dBu.select(2, t)");
  w.line(2, "ys.append((h * Cm.select(1, t).unsqueeze(1)).sum(-1))");
  w.line(1, "y = torch.stack(ys, 2) + u * " + w.p(P + "D") + ".unsqueeze(-1)");
  w.line(1, "y = y * torch.silu(z)");
  w.line(1, "return torch.linear(y.transpose(1, 2), " + w.p(P + "out_proj.weight") + ", " + w.opt(P + "out_proj.bias") + ")");
}

std::string rms(ScriptWriter& w, const std::string& native, const std::string& v) {
  return v + " * torch.rsqrt(" + v + ".pow(2).mean(-1, keepdim=True) + 1.0000000000000001e-05) * " + w.p(native);
}

void emit_mamba(ScriptWriter& w, const QNetworkImpl& net) {
  const int64_t n = net.config().mamba.n_layers;
  for (int64_t i = 0; i < n; ++i) emit_mamba_block(w, i);
  w.line(0, "def encode(self, e: Tensor) -> Tensor:");
  if (n == 1) {
    w.line(1, "x = self.block0(e)");
    w.line(1, "return x.select(1, x.size(1) - 1)");
    return;
  }
  w.line(1, "x = e");
  for (int64_t i = 0; i < n; ++i) {
    w.line(1, "xn = " + rms(w, "encoder.norm" + std::to_string(i) + ".weight", "x"));
    w.line(1, "x = x + self.block" + std::to_string(i) + "(xn)");
  }
  w.line(1, "x = x.select(1, x.size(1) - 1)");
  w.line(1, "return " + rms(w, "encoder.norm_f.weight", "x"));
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
  const bool bounded = net.config().encoder == "transformer";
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
  if (net.config().encoder == "dqn") {
    // The plain DQN embeds only the last observation (models/encoder.cpp).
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
  const std::string& kind = net.config().encoder;
  emit_embedding(w, net);
  if (kind == "lstm") emit_lstm(w, net);
  else if (kind == "transformer") emit_transformer(w, net);
  else if (kind == "mamba") emit_mamba(w, net);
  else if (kind != "dqn") throw std::invalid_argument("policy export: unknown encoder kind '" + kind + "'");
  emit_head(w, net);
  emit_forward(w, net);
  return w.finish();
}

}  // namespace mdqn::models
