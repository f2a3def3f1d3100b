#pragma once
// Plain DQN (`model.encoder: dqn`): the embedding of the last observation, no temporal model. Also
// the `no_encoder` ablation.
#include "models/encoder.h"

namespace mdqn::models {

class DqnEncoderImpl : public EncoderImpl {
 public:
  DqnEncoderImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length, int64_t members);

 protected:
  torch::Tensor encode(const torch::Tensor& emb) override;
  bool uses_history() const override { return false; }
};

}  // namespace mdqn::models
