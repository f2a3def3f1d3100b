// DTQN-style causal transformer encoder.
#include "models/encoders/transformer.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "fields/field_check.h"
#include "models/encoders/encoder_kind.h"
#include "models/export/script_writer.h"

namespace mdqn::models {

void TransformerConfig::visit(fields::FieldVisitor& v, const QNetworkConfig& net) {
  v.field("n_layers", n_layers, fields::int_range(1, 64), "transformer layers");
  v.field("n_heads", n_heads, fields::int_range(1, 1024), "attention heads; must divide d_model");
  v.field("ffn_mult", ffn_mult, fields::int_range(1, 64), "FFN hidden width = ffn_mult * d_model");
  v.field("dropout", dropout, fields::in_range(0.0, 0.99), "dropout after attention and FFN");
  v.field("pre_ln", pre_ln, "pre-LN layers (false: post-LN, the DTQN default)");
  v.rule("n_heads", n_heads >= 1 && net.d_model % n_heads != 0
                        ? "expected a divisor of model.d_model (" + std::to_string(net.d_model) + "), got " +
                              std::to_string(n_heads)
                        : "");
}

namespace {

void init_dtqn(torch::nn::Module& m) {
  torch::NoGradGuard no_grad;
  for (auto& item : m.named_modules()) {
    if (auto* lin = item.value()->as<PopLinear>()) {
      lin->weight.normal_(0.0, 0.02);
      if (lin->bias.defined()) lin->bias.zero_();
    }
  }
}

}  // namespace

CausalSelfAttentionImpl::CausalSelfAttentionImpl(int64_t members, int64_t d_model, int64_t n_heads) : n_heads_(n_heads) {
  if (n_heads < 1 || d_model % n_heads != 0)
    throw std::invalid_argument("TransformerEncoder: transformer.n_heads must divide d_model (" +
                                std::to_string(d_model) + "), got " + std::to_string(n_heads));
  qkv = register_module("qkv", PopLinear(members, d_model, 3 * d_model));
  out = register_module("out", PopLinear(members, d_model, d_model));
}

torch::Tensor CausalSelfAttentionImpl::forward(const torch::Tensor& x, bool last_only) {
  const int64_t P = x.size(0), B = x.size(1), T = x.size(2), d = x.size(3), hd = d / n_heads_;
  // (P, B, T, 3, H, hd) -> three (P, B, H, T, hd)
  const torch::Tensor qkv_t = qkv->forward(x).view({P, B, T, 3, n_heads_, hd}).permute({3, 0, 1, 4, 2, 5});
  const torch::Tensor k = qkv_t[1], v = qkv_t[2];
  const torch::Tensor q = last_only ? qkv_t[0].narrow(3, T - 1, 1) : qkv_t[0];
  const int64_t Tq = q.size(3);
  torch::Tensor scores = torch::matmul(q, k.transpose(-2, -1)) * (1.0 / std::sqrt(static_cast<double>(hd)));
  if (!last_only) {
    const torch::Tensor future = torch::ones({T, T}, torch::TensorOptions().dtype(torch::kBool).device(x.device())).triu(1);
    scores = scores.masked_fill(future, -std::numeric_limits<float>::infinity());
  }
  const torch::Tensor ctx = torch::matmul(torch::softmax(scores, -1), v);  // (P, B, H, Tq, hd)
  return out->forward(ctx.transpose(2, 3).reshape({P, B, Tq, d}));
}

TransformerLayerImpl::TransformerLayerImpl(int64_t members, int64_t d_model, const TransformerConfig& cfg)
    : pre_ln_(cfg.pre_ln) {
  attn_ = register_module("attn", CausalSelfAttention(members, d_model, cfg.n_heads));
  ln1_ = register_module("ln1", PopLayerNorm(members, d_model));
  ln2_ = register_module("ln2", PopLayerNorm(members, d_model));
  ffn_ = register_module("ffn", torch::nn::Sequential(PopLinear(members, d_model, cfg.ffn_mult * d_model),
                                                      torch::nn::ReLU(),
                                                      PopLinear(members, cfg.ffn_mult * d_model, d_model)));
  dropout_ = register_module("dropout", torch::nn::Dropout(cfg.dropout));
}

torch::Tensor TransformerLayerImpl::forward(const torch::Tensor& x, bool last_only) {
  // The residual stream keeps only the positions that are computed.
  const torch::Tensor res = last_only ? x.narrow(2, x.size(2) - 1, 1) : x;
  if (pre_ln_) {
    torch::Tensor h = res + dropout_->forward(torch::relu(attn_->forward(ln1_->forward(x), last_only)));
    return h + dropout_->forward(torch::relu(ffn_->forward(ln2_->forward(h))));
  }
  torch::Tensor h = ln1_->forward(res + dropout_->forward(torch::relu(attn_->forward(x, last_only))));
  return ln2_->forward(h + dropout_->forward(torch::relu(ffn_->forward(h))));
}

TransformerEncoderImpl::TransformerEncoderImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape,
                                               int64_t sequence_length, int64_t members)
    : EncoderImpl(cfg, std::move(obs_shape), sequence_length, members) {
  const TransformerConfig& o = cfg.options<TransformerConfig>();
  fields::check_fields(o, "model.transformer", cfg);
  pos_emb_ = register_parameter("pos_emb", torch::zeros({members, sequence_length, cfg.d_model}));
  for (int64_t i = 0; i < o.n_layers; ++i) {
    layers_.push_back(
        register_module("layer" + std::to_string(i), TransformerLayer(members, cfg.d_model, o)));
    init_dtqn(*layers_.back());
  }
}

torch::Tensor TransformerEncoderImpl::encode(const torch::Tensor& emb) {
  const int64_t T = emb.size(2);
  TORCH_CHECK(T <= pos_emb_.size(1), "TransformerEncoder: sequence length T = ", T,
              " exceeds the positional table built for sequence_length = ", pos_emb_.size(1));
  torch::Tensor x = emb + pos_emb_.narrow(1, 0, T).unsqueeze(1);
  for (size_t i = 0; i + 1 < layers_.size(); ++i) x = layers_[i]->forward(x);
  return layers_.back()->forward(x, /*last_only=*/true).select(2, 0);
}

namespace {
void emit_transformer(ScriptWriter& w, const QNetworkImpl& net) {
  const auto& cfg = net.config();
  const int64_t d = cfg.d_model, H = cfg.options<TransformerConfig>().n_heads, hd = d / H;
  const std::string ds = std::to_string(d);
  for (int64_t i = 0; i < cfg.options<TransformerConfig>().n_layers; ++i) {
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
    w.line(1, "scores = torch.matmul(qkv[0], qkv[1].transpose(-2, -1)) * " + script_float(1.0 / std::sqrt(static_cast<double>(hd))));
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
    if (cfg.options<TransformerConfig>().pre_ln) {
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
  for (int64_t i = 0; i < cfg.options<TransformerConfig>().n_layers; ++i) w.line(1, "x = self.layer" + std::to_string(i) + "(x)");
  w.line(1, "return x.select(1, T - 1)");
}

}  // namespace

EncoderKind transformer_encoder_kind() {
  EncoderKind k;
  k.name = "transformer";
  k.display_name = "Transformer-DQN";
  k.summary = "DTQN-style causal transformer with a learned positional table";
  k.plot_color = "tab:green";
  k.default_options = [] { return EncoderOptions::of(TransformerConfig{}); };
  k.make = [](const QNetworkConfig& cfg, const std::vector<int64_t>& obs_shape, int64_t T, int64_t members) {
    return std::make_shared<TransformerEncoderImpl>(cfg, obs_shape, T, members);
  };
  k.emit_torchscript = emit_transformer;
  k.bounded_sequence = true;
  return k;
}

}  // namespace mdqn::models
