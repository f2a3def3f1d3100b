// Mamba encoder over the embedded sequence.
#include "models/mamba_encoder.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace mdqn::models {

MambaEncoderImpl::MambaEncoderImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length,
                                   int64_t members)
    : EncoderImpl(cfg, std::move(obs_shape), sequence_length, members) {
  const int64_t n = cfg.mamba.n_layers;
  if (n < 1) throw std::invalid_argument("MambaEncoder: mamba.n_layers must be >= 1, got " + std::to_string(n));
  for (int64_t i = 0; i < n; ++i) {
    blocks_.push_back(register_module("block" + std::to_string(i), MambaBlock(cfg.d_model, cfg.mamba, members)));
    if (n > 1) {
      norms_.push_back(register_module("norm" + std::to_string(i), RMSNorm(members, cfg.d_model)));
      // GPT-2-style residual rescaling of the backbone init (idempotent, default Linear init first).
      torch::NoGradGuard no_grad;
      blocks_.back()->out_proj->weight.div_(std::sqrt(static_cast<double>(n)));
    }
  }
  if (n > 1) norm_f_ = register_module("norm_f", RMSNorm(members, cfg.d_model));
}

torch::Tensor MambaEncoderImpl::encode(const torch::Tensor& emb) {
  torch::Tensor x;
  // The latent is the last step, so the last block projects only that step (causality makes the
  // result identical to projecting all steps and selecting).
  if (blocks_.size() == 1) {
    x = blocks_[0]->forward(emb, /*last_only=*/true);
  } else {
    x = emb;
    for (size_t i = 0; i + 1 < blocks_.size(); ++i) x = x + blocks_[i]->forward(norms_[i]->forward(x));
    const size_t k = blocks_.size() - 1;
    x = x.narrow(2, x.size(2) - 1, 1) + blocks_[k]->forward(norms_[k]->forward(x), /*last_only=*/true);
    // RMSNorm is per token, so normalising only the last step gives the same latent.
    return norm_f_->forward(x.select(2, x.size(2) - 1));
  }
  return x.select(2, x.size(2) - 1);
}

}  // namespace mdqn::models
