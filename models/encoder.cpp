// Encoder base (embedding + last-step output) and the factory over the registered kinds.
#include "models/encoder.h"

#include <stdexcept>
#include <string>

#include "fields/field_check.h"
#include "models/encoders/encoder_kind.h"

namespace mdqn::models {

EncoderImpl::EncoderImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length,
                         int64_t members)
    : d_model_(cfg.d_model), sequence_length_(sequence_length), members_(members) {
  if (sequence_length < 1)
    throw std::invalid_argument("Encoder: sequence_length must be >= 1, got " + std::to_string(sequence_length));
  if (members < 1) throw std::invalid_argument("Encoder: members must be >= 1, got " + std::to_string(members));
  embedding_ = register_module("embedding", InputEmbedding(cfg.embedding, std::move(obs_shape), cfg.d_model, members));
}

torch::Tensor EncoderImpl::forward(const torch::Tensor& obs_seq) {
  const int64_t obs_dims = static_cast<int64_t>(embedding_->obs_shape().size());
  if (members_ == 1 && obs_seq.dim() == obs_dims + 2) return forward(obs_seq.unsqueeze(0)).squeeze(0);  // (B, T, *obs)
  TORCH_CHECK(obs_seq.dim() >= 3 && obs_seq.size(2) >= 1,
              "Encoder: obs_seq must have shape (P, B, T, *obs) with T >= 1, got ", obs_seq.sizes());
  const int64_t T = obs_seq.size(2);
  return encode(embedding_->forward(uses_history() ? obs_seq : obs_seq.narrow(2, T - 1, 1)));
}

std::shared_ptr<EncoderImpl> make_encoder(const QNetworkConfig& cfg, const std::vector<int64_t>& obs_shape,
                                          int64_t sequence_length, int64_t members) {
  // The same field list and ranges the YAML decoder applies (model_config.cpp), for hand-made configs.
  fields::check_fields(cfg, "model");
  return encoder_kind(cfg.encoder).make(cfg, obs_shape, sequence_length, members);
}

}  // namespace mdqn::models
