#pragma once
// DTQN-style transformer encoder (`model.encoder: transformer`; Esslinger et al. 2022): learned
// positional embedding (zeros at init), causal self-attention, post-LN by default.
#include <torch/torch.h>

#include <vector>

#include "models/encoder.h"
#include "models/population_layers.h"

namespace mdqn::models {

/// The `model.transformer` section.
struct TransformerConfig {
  static constexpr const char* kKind = "transformer";
  int64_t n_layers = 2;
  int64_t n_heads = 8;      ///< must divide d_model
  int64_t ffn_mult = 4;     ///< FFN hidden = ffn_mult * d_model
  double dropout = 0.0;
  bool pre_ln = false;      ///< false = post-LN (DTQN default)
  void visit(fields::FieldVisitor& v, const QNetworkConfig& net);
};

/// Causal multi-head self-attention on (P, B, T, d_model); position t attends to positions <= t.
/// last_only: only the last position's output, (P, B, 1, d_model) (its query sees every key, so no mask).
class CausalSelfAttentionImpl : public torch::nn::Module {
 public:
  CausalSelfAttentionImpl(int64_t members, int64_t d_model, int64_t n_heads);
  torch::Tensor forward(const torch::Tensor& x, bool last_only = false);
  PopLinear qkv{nullptr}, out{nullptr};

 private:
  int64_t n_heads_;
};
TORCH_MODULE(CausalSelfAttention);

/// One DTQN layer. Post-LN: x = LN1(x + ReLU(attn(x))); x = LN2(x + ReLU(ffn(x))).
/// Pre-LN ("identity map reordering"): x += ReLU(attn(LN1(x))); x += ReLU(ffn(LN2(x))).
/// last_only: the last position only, (P, B, 1, d_model). The encoder's last layer uses it since the Q
/// head reads one position: the FFN, output projection and norms then run on 1 of T tokens.
class TransformerLayerImpl : public torch::nn::Module {
 public:
  TransformerLayerImpl(int64_t members, int64_t d_model, const TransformerConfig& cfg);
  torch::Tensor forward(const torch::Tensor& x, bool last_only = false);

 private:
  bool pre_ln_;
  CausalSelfAttention attn_{nullptr};
  PopLayerNorm ln1_{nullptr}, ln2_{nullptr};
  torch::nn::Sequential ffn_{nullptr};
  torch::nn::Dropout dropout_{nullptr};
};
TORCH_MODULE(TransformerLayer);

/// Accepts 1 <= T <= sequence_length (position i uses row i of the table). Init as DTQN: normal(0,
/// 0.02) linear weights, zero biases, LayerNorm weight 1, positional table zeros.
class TransformerEncoderImpl : public EncoderImpl {
 public:
  TransformerEncoderImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length,
                         int64_t members);

 protected:
  torch::Tensor encode(const torch::Tensor& emb) override;

 private:
  torch::Tensor pos_emb_;  // (P, sequence_length, d_model)
  std::vector<TransformerLayer> layers_;
};

}  // namespace mdqn::models
