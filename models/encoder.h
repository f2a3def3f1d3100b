#pragma once
// Sequence encoders: (P, B, T, *obs_shape) -> latent (P, B, d_model), the output at the last time
// step, for each of P population members (P = 1: a single run). Every kind embeds each step with the
// same InputEmbedding, so only the temporal model varies.
#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "models/embedding.h"
#include "models/model_config.h"
#include "models/population_layers.h"

namespace mdqn::models {

/// Base of every encoder kind. Subclasses implement encode() on the embedded sequence.
class EncoderImpl : public torch::nn::Module {
 public:
  /// obs_seq (P, B, T, *obs_shape), T >= 1, float32 (uint8 for pixel embeddings) -> (P, B, d_model);
  /// a one-member encoder also takes (B, T, *obs_shape) -> (B, d_model).
  torch::Tensor forward(const torch::Tensor& obs_seq);
  int64_t d_model() const { return d_model_; }
  int64_t members() const { return members_; }
  /// The longest T accepted (the transformer's positional table); sequence-free kinds accept any T.
  int64_t sequence_length() const { return sequence_length_; }

 protected:
  EncoderImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length, int64_t members);
  /// emb (P, B, T, d_model) -> (P, B, d_model).
  virtual torch::Tensor encode(const torch::Tensor& emb) = 0;
  /// false: only the last observation is embedded (the plain DQN never looks further back).
  virtual bool uses_history() const { return true; }

 private:
  InputEmbedding embedding_{nullptr};
  int64_t d_model_;
  int64_t sequence_length_;
  int64_t members_;
};

/// Builds the encoder of the kind registered as cfg.encoder (models/encoders/kinds.def) with
/// `members` stacked members; throws std::invalid_argument for an unknown kind or invalid sizes.
std::shared_ptr<EncoderImpl> make_encoder(const QNetworkConfig& cfg, const std::vector<int64_t>& obs_shape,
                                          int64_t sequence_length, int64_t members = 1);

}  // namespace mdqn::models
