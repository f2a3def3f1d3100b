#pragma once
// Configuration of the Q-network: shared input embedding, temporal encoder, Q head.
// Plain aggregates: a default-constructed config is valid (the paper's highway preset shape).
// YAML decoding: core/config_yaml_models.cpp (change both together).
#include <cstdint>
#include <string>
#include <vector>

namespace mdqn::models {

/// Input embedding applied to every time step, shared by all encoder kinds.
struct EmbeddingConfig {
  /// "mlp" for vector observations, "nature_cnn" for (frames, 84, 84) uint8 pixels.
  std::string kind = "mlp";
  /// Hidden widths of the MLP before the projection to d_model (ReLU after each layer).
  std::vector<int64_t> hidden = {256};
};

/// Mamba-1 mixer (mamba-ssm defaults unless noted).
struct MambaConfig {
  int64_t d_state = 32;     ///< N, state size per channel; 1..256 (paper: 32 highway, 64 LunarLander)
  int64_t d_conv = 4;       ///< depthwise causal conv width, >= 1
  int64_t expand = 2;       ///< d_inner = expand * d_model
  int64_t dt_rank = 0;      ///< 0 = ceil(d_model / 16)
  double dt_min = 0.001;    ///< dt init range lower bound, > 0
  double dt_max = 0.1;      ///< dt init range upper bound, >= dt_min
  double dt_init_floor = 1e-4;
  bool conv_bias = true;
  bool bias = false;        ///< bias of in_proj / out_proj
  int64_t n_layers = 1;     ///< > 1 wraps each block in pre-norm RMSNorm residual (spec §1.5)
};

/// LSTM encoder (DRQN "random updates" with zero initial state).
struct LstmConfig {
  int64_t hidden = 0;       ///< 0 = d_model
  int64_t num_layers = 1;
};

/// DTQN-style transformer encoder.
struct TransformerConfig {
  int64_t n_layers = 2;
  int64_t n_heads = 8;      ///< must divide d_model
  int64_t ffn_mult = 4;     ///< FFN hidden = ffn_mult * d_model
  double dropout = 0.0;
  bool pre_ln = false;      ///< false = post-LN (DTQN default)
};

/// The temporal encoder kinds, in the order the benchmarks and tables list them (QNetworkConfig::encoder).
inline const std::vector<std::string> kEncoderKinds = {"dqn", "lstm", "transformer", "mamba"};

/// Whole Q-network: embedding -> encoder -> head.
struct QNetworkConfig {
  /// Temporal encoder: "dqn" (last observation only), "lstm", "transformer", "mamba".
  std::string encoder = "mamba";
  int64_t d_model = 128;                ///< latent width produced by every encoder
  EmbeddingConfig embedding;
  MambaConfig mamba;
  LstmConfig lstm;
  TransformerConfig transformer;
  std::vector<int64_t> head_hidden = {}; ///< hidden widths of the Q head MLP ({} = one Linear)
  bool dueling = false;
};

}  // namespace mdqn::models
