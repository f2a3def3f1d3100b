// DTQN-style causal transformer encoder.
#include "models/transformer_encoder.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace mdqn::models {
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
  if (cfg.ffn_mult < 1)
    throw std::invalid_argument("TransformerEncoder: transformer.ffn_mult must be >= 1, got " + std::to_string(cfg.ffn_mult));
  if (!(cfg.dropout >= 0.0 && cfg.dropout < 1.0))
    throw std::invalid_argument("TransformerEncoder: transformer.dropout must be in [0, 1), got " + std::to_string(cfg.dropout));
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
  if (cfg.transformer.n_layers < 1)
    throw std::invalid_argument("TransformerEncoder: transformer.n_layers must be >= 1, got " +
                                std::to_string(cfg.transformer.n_layers));
  pos_emb_ = register_parameter("pos_emb", torch::zeros({members, sequence_length, cfg.d_model}));
  for (int64_t i = 0; i < cfg.transformer.n_layers; ++i) {
    layers_.push_back(
        register_module("layer" + std::to_string(i), TransformerLayer(members, cfg.d_model, cfg.transformer)));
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

}  // namespace mdqn::models
