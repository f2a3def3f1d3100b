// The Mamba encoder over the embedded sequence, its TorchScript emitter and its registration.
#include "models/encoders/mamba.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "models/encoders/encoder_kind.h"
#include "models/export/script_writer.h"

namespace mdqn::models {

MambaEncoderImpl::MambaEncoderImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length,
                                   int64_t members)
    : EncoderImpl(cfg, std::move(obs_shape), sequence_length, members) {
  const MambaConfig& o = cfg.options<MambaConfig>();
  const int64_t n = o.n_layers;
  for (int64_t i = 0; i < n; ++i) {
    blocks_.push_back(register_module("block" + std::to_string(i), MambaBlock(cfg.d_model, o, members)));
    if (n > 1) {
      norms_.push_back(register_module("norm" + std::to_string(i), RMSNorm(members, cfg.d_model)));
      // GPT-2-style residual rescaling of the backbone init (idempotent, default Linear init first).
      torch::NoGradGuard no_grad;
      blocks_.back()->out_proj->weight.div_(std::sqrt(static_cast<double>(n)));
    }
  }
  if (n > 1) norm_f_ = register_module("norm_f", RMSNorm(members, cfg.d_model));
}

torch::Tensor MambaEncoderImpl::encode(const torch::Tensor& emb) {
  torch::Tensor x;
  // The latent is the last step, so the last block projects only that step (causality makes the
  // result identical to projecting all steps and selecting).
  if (blocks_.size() == 1) {
    x = blocks_[0]->forward(emb, /*last_only=*/true);
  } else {
    x = emb;
    for (size_t i = 0; i + 1 < blocks_.size(); ++i) x = x + blocks_[i]->forward(norms_[i]->forward(x));
    const size_t k = blocks_.size() - 1;
    x = x.narrow(2, x.size(2) - 1, 1) + blocks_[k]->forward(norms_[k]->forward(x), /*last_only=*/true);
    // RMSNorm is per token, so normalising only the last step gives the same latent.
    return norm_f_->forward(x.select(2, x.size(2) - 1));
  }
  return x.select(2, x.size(2) - 1);
}

namespace {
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
  const int64_t n = net.config().options<MambaConfig>().n_layers;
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

}  // namespace

EncoderKind mamba_encoder_kind() {
  EncoderKind k;
  k.name = "mamba";
  k.display_name = "Mamba-DQN";
  k.summary = "Mamba-1 selective state-space blocks";
  k.plot_color = "tab:red";
  k.default_options = [] { return EncoderOptions::of(MambaConfig{}); };
  k.make = [](const QNetworkConfig& cfg, const std::vector<int64_t>& obs_shape, int64_t T, int64_t members) {
    return std::make_shared<MambaEncoderImpl>(cfg, obs_shape, T, members);
  };
  k.emit_torchscript = emit_mamba;
  return k;
}

}  // namespace mdqn::models
