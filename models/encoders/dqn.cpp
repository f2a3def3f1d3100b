// The plain DQN encoder and its registration.
#include "models/encoders/dqn.h"

#include "models/encoders/encoder_kind.h"

namespace mdqn::models {

DqnEncoderImpl::DqnEncoderImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length,
                               int64_t members)
    : EncoderImpl(cfg, std::move(obs_shape), sequence_length, members) {}

torch::Tensor DqnEncoderImpl::encode(const torch::Tensor& emb) { return emb.select(2, emb.size(2) - 1); }

EncoderKind dqn_encoder_kind() {
  EncoderKind k;
  k.name = "dqn";
  k.display_name = "DQN";
  k.summary = "no temporal model: the Q head sees the last observation's embedding";
  k.plot_color = "tab:orange";
  k.make = [](const QNetworkConfig& cfg, const std::vector<int64_t>& obs_shape, int64_t T, int64_t members) {
    return std::make_shared<DqnEncoderImpl>(cfg, obs_shape, T, members);
  };
  // No emit_torchscript: the exported forward embeds only the last observation.
  return k;
}

}  // namespace mdqn::models
