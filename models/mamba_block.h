#pragma once
// Mamba-1 mixer (mamba-ssm's `Mamba`, the slow path) with mamba-ssm's initialisation, plus RMSNorm.
// Spec: shared/specs/mamba-selective-scan.md §1-2.
#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "models/model_config.h"

namespace mdqn::models {

/// x * (mean(x^2) + eps)^-1/2 * weight over the last dimension; weight starts at ones.
class RMSNormImpl : public torch::nn::Module {
 public:
  explicit RMSNormImpl(int64_t dim, double eps = 1e-5);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  double eps_;
  torch::Tensor weight_;
};
TORCH_MODULE(RMSNorm);

/// Recurrent state of one block for step-wise acting: conv_state holds the last d_conv pre-conv
/// inputs (oldest first), ssm_state the scan state.
struct MambaState {
  torch::Tensor conv_state;  ///< (B, d_inner, d_conv)
  torch::Tensor ssm_state;   ///< (B, d_inner, d_state)
};

/// in_proj -> depthwise causal conv1d + SiLU -> x_proj (dt, B, C) -> dt_proj -> selective scan
/// (softplus dt, D skip, SiLU(z) gate) -> out_proj. d_inner = expand * d_model.
class MambaBlockImpl : public torch::nn::Module {
 public:
  /// Throws std::invalid_argument for sizes out of range (d_state 1..256, d_conv >= 1, ...).
  MambaBlockImpl(int64_t d_model, const MambaConfig& cfg);

  /// x (B, L, d_model) -> (B, L, d_model); with last_only, (B, 1, d_model), the same values as the
  /// full output's last step, for encoders that read only it: the gate z and C are projected for
  /// the last step alone, the scan produces only that step (it still runs the state over all L),
  /// and only that step goes through out_proj.
  torch::Tensor forward(const torch::Tensor& x, bool last_only = false);

  /// Zero state for a batch of `batch` sequences.
  MambaState initial_state(int64_t batch) const;
  /// One token x_t (B, d_model) -> (B, d_model), updating `state` (spec §1.4). Plain ATen ops; from a
  /// zero state, L calls reproduce forward()'s outputs step by step.
  torch::Tensor step(const torch::Tensor& x_t, MambaState& state);

  int64_t d_inner() const { return d_inner_; }
  int64_t dt_rank() const { return dt_rank_; }
  /// A_log and D (mamba-ssm's _no_weight_decay).
  std::vector<torch::Tensor> no_weight_decay_parameters() const { return {A_log_, D_}; }

  torch::nn::Linear in_proj{nullptr}, x_proj{nullptr}, dt_proj{nullptr}, out_proj{nullptr};
  torch::nn::Conv1d conv1d{nullptr};

 private:
  int64_t d_model_, d_inner_, d_state_, d_conv_, dt_rank_;
  torch::Tensor A_log_, D_;
};
TORCH_MODULE(MambaBlock);

}  // namespace mdqn::models
