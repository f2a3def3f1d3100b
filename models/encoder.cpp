// Encoder base (embedding + last-step output), the DQN and LSTM encoders, and the kind factory.
#include "models/encoder.h"

#include <stdexcept>
#include <string>

#include "models/mamba_encoder.h"
#include "models/transformer_encoder.h"

namespace mdqn::models {

EncoderImpl::EncoderImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length)
    : d_model_(cfg.d_model), sequence_length_(sequence_length) {
  if (sequence_length < 1)
    throw std::invalid_argument("Encoder: sequence_length must be >= 1, got " + std::to_string(sequence_length));
  embedding_ = register_module("embedding", InputEmbedding(cfg.embedding, std::move(obs_shape), cfg.d_model));
}

torch::Tensor EncoderImpl::forward(const torch::Tensor& obs_seq) {
  TORCH_CHECK(obs_seq.dim() >= 2 && obs_seq.size(1) >= 1, "Encoder: obs_seq must have shape (B, T, *obs) with T >= 1, got ",
              obs_seq.sizes());
  const int64_t T = obs_seq.size(1);
  return encode(embedding_->forward(uses_history() ? obs_seq : obs_seq.narrow(1, T - 1, 1)));
}

DqnEncoderImpl::DqnEncoderImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length)
    : EncoderImpl(cfg, std::move(obs_shape), sequence_length) {}

torch::Tensor DqnEncoderImpl::encode(const torch::Tensor& emb) { return emb.select(1, emb.size(1) - 1); }

LstmEncoderImpl::LstmEncoderImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length)
    : EncoderImpl(cfg, std::move(obs_shape), sequence_length) {
  const int64_t hidden = cfg.lstm.hidden > 0 ? cfg.lstm.hidden : cfg.d_model;
  if (cfg.lstm.num_layers < 1)
    throw std::invalid_argument("LstmEncoder: lstm.num_layers must be >= 1, got " + std::to_string(cfg.lstm.num_layers));
  lstm_ = register_module(
      "lstm", torch::nn::LSTM(torch::nn::LSTMOptions(cfg.d_model, hidden).num_layers(cfg.lstm.num_layers).batch_first(true)));
  if (hidden != cfg.d_model) proj_ = register_module("proj", torch::nn::Linear(hidden, cfg.d_model));
}

torch::Tensor LstmEncoderImpl::encode(const torch::Tensor& emb) {
  const torch::Tensor out = std::get<0>(lstm_->forward(emb));  // (B, T, hidden), zero initial state
  torch::Tensor last = out.select(1, out.size(1) - 1);
  return proj_ ? proj_->forward(last) : last;
}

std::shared_ptr<EncoderImpl> make_encoder(const QNetworkConfig& cfg, const std::vector<int64_t>& obs_shape,
                                          int64_t sequence_length) {
  if (cfg.d_model < 1) throw std::invalid_argument("model.d_model must be >= 1, got " + std::to_string(cfg.d_model));
  if (cfg.encoder == "dqn") return std::make_shared<DqnEncoderImpl>(cfg, obs_shape, sequence_length);
  if (cfg.encoder == "lstm") return std::make_shared<LstmEncoderImpl>(cfg, obs_shape, sequence_length);
  if (cfg.encoder == "transformer") return std::make_shared<TransformerEncoderImpl>(cfg, obs_shape, sequence_length);
  if (cfg.encoder == "mamba") return std::make_shared<MambaEncoderImpl>(cfg, obs_shape, sequence_length);
  throw std::invalid_argument("model.encoder must be one of dqn, lstm, transformer, mamba; got '" + cfg.encoder + "'");
}

}  // namespace mdqn::models
