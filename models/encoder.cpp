// Encoder base (embedding + last-step output), the DQN and LSTM encoders, and the kind factory.
#include "models/encoder.h"

#include <stdexcept>
#include <string>

#include "models/mamba_encoder.h"
#include "models/transformer_encoder.h"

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

DqnEncoderImpl::DqnEncoderImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length,
                               int64_t members)
    : EncoderImpl(cfg, std::move(obs_shape), sequence_length, members) {}

torch::Tensor DqnEncoderImpl::encode(const torch::Tensor& emb) { return emb.select(2, emb.size(2) - 1); }

LstmEncoderImpl::LstmEncoderImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length,
                                 int64_t members)
    : EncoderImpl(cfg, std::move(obs_shape), sequence_length, members) {
  const int64_t hidden = cfg.lstm.hidden > 0 ? cfg.lstm.hidden : cfg.d_model;
  if (cfg.lstm.num_layers < 1)
    throw std::invalid_argument("LstmEncoder: lstm.num_layers must be >= 1, got " + std::to_string(cfg.lstm.num_layers));
  lstm_ = register_module("lstm", PopLstm(members, cfg.d_model, hidden, cfg.lstm.num_layers));
  if (hidden != cfg.d_model) proj_ = register_module("proj", PopLinear(members, hidden, cfg.d_model));
}

torch::Tensor LstmEncoderImpl::encode(const torch::Tensor& emb) {
  const torch::Tensor last = lstm_->forward_last(emb);  // (P, B, hidden), zero initial state
  return proj_ ? proj_->forward(last) : last;
}

std::shared_ptr<EncoderImpl> make_encoder(const QNetworkConfig& cfg, const std::vector<int64_t>& obs_shape,
                                          int64_t sequence_length, int64_t members) {
  if (cfg.d_model < 1) throw std::invalid_argument("model.d_model must be >= 1, got " + std::to_string(cfg.d_model));
  if (cfg.encoder == "dqn") return std::make_shared<DqnEncoderImpl>(cfg, obs_shape, sequence_length, members);
  if (cfg.encoder == "lstm") return std::make_shared<LstmEncoderImpl>(cfg, obs_shape, sequence_length, members);
  if (cfg.encoder == "transformer")
    return std::make_shared<TransformerEncoderImpl>(cfg, obs_shape, sequence_length, members);
  if (cfg.encoder == "mamba") return std::make_shared<MambaEncoderImpl>(cfg, obs_shape, sequence_length, members);
  throw std::invalid_argument("model.encoder must be one of dqn, lstm, transformer, mamba; got '" + cfg.encoder + "'");
}

}  // namespace mdqn::models
