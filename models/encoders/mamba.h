#pragma once
// Mamba encoder (`model.encoder: mamba`): embedding -> n_layers Mamba blocks -> latent at the last
// time step.
#include <torch/torch.h>

#include "models/encoder.h"
#include "models/mamba_block.h"

namespace mdqn::models {

/// n_layers = 1: one bare block, the authors' shape (docs/models.md).
/// n_layers > 1: pre-norm residual blocks x += block(RMSNorm(x)) and a final RMSNorm (mamba-ssm's MixerModel),
/// with out_proj rescaled by 1/sqrt(n_layers) (GPT-2-style residual scaling, as mamba-ssm).
class MambaEncoderImpl : public EncoderImpl {
 public:
  MambaEncoderImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length,
                   int64_t members);
  const std::vector<MambaBlock>& blocks() const { return blocks_; }

 protected:
  torch::Tensor encode(const torch::Tensor& emb) override;

 private:
  std::vector<MambaBlock> blocks_;
  std::vector<RMSNorm> norms_;
  RMSNorm norm_f_{nullptr};
};

}  // namespace mdqn::models
