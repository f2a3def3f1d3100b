#pragma once
// Mamba-1 mixer (mamba-ssm's `Mamba`, the slow path) with mamba-ssm's initialisation, for P stacked
// population members (P = 1: a single run). Spec of the block: docs/models.md.
#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "fields/field_visitor.h"
#include "models/population_layers.h"

namespace mdqn::models {

struct QNetworkConfig;

/// Mamba-1 mixer options, the `model.mamba` section (mamba-ssm defaults unless noted).
struct MambaConfig {
  static constexpr const char* kKind = "mamba";
  int64_t d_state = 32;     ///< N, state size per channel (paper: 32 highway, 64 LunarLander)
  int64_t d_conv = 4;       ///< depthwise causal conv width
  int64_t expand = 2;       ///< d_inner = expand * d_model
  int64_t dt_rank = 0;      ///< 0 = ceil(d_model / 16)
  double dt_min = 0.001;    ///< dt init range lower bound
  double dt_max = 0.1;      ///< dt init range upper bound, >= dt_min
  double dt_init_floor = 1e-4;
  bool conv_bias = true;
  bool bias = false;        ///< bias of in_proj / out_proj
  int64_t n_layers = 1;     ///< > 1 wraps each block in pre-norm RMSNorm residual (docs/models.md)
  void visit(fields::FieldVisitor& v);
  void visit(fields::FieldVisitor& v, const QNetworkConfig&) { visit(v); }
};

/// The block's depthwise causal conv1d of P members: weight (P, channels, K), bias (P, channels).
/// Initialised like torch::nn::Conv1d(C, C, K, groups = C): U(+-1/sqrt(K)) for both.
class CausalConv1dImpl : public torch::nn::Module {
 public:
  CausalConv1dImpl(int64_t members, int64_t channels, int64_t kernel, bool bias);
  /// x (P, B, L, channels), channel stride 1 -> (P, B, L, channels) contiguous (ops::causal_conv1d).
  torch::Tensor forward(const torch::Tensor& x);
  torch::Tensor weight, bias;  ///< bias undefined without conv_bias
};
TORCH_MODULE(CausalConv1d);

/// Recurrent state of one block for step-wise acting: conv_state holds the last d_conv pre-conv
/// inputs (oldest first), ssm_state the scan state.
struct MambaState {
  torch::Tensor conv_state;  ///< (P, B, d_inner, d_conv)
  torch::Tensor ssm_state;   ///< (P, B, d_inner, d_state)
};

/// in_proj -> depthwise causal conv1d + SiLU -> x_proj (dt, B, C) -> dt_proj -> selective scan
/// (softplus dt, D skip, SiLU(z) gate) -> out_proj. d_inner = expand * d_model.
class MambaBlockImpl : public torch::nn::Module {
 public:
  /// Throws std::invalid_argument for sizes out of range (d_state 1..256, d_conv >= 1, ...).
  MambaBlockImpl(int64_t d_model, const MambaConfig& cfg, int64_t members = 1);

  /// x (P, B, L, d_model) -> (P, B, L, d_model); with last_only, (P, B, 1, d_model), the same values
  /// as the full output's last step, for encoders that read only it: the gate z and C are projected
  /// for the last step alone, the scan produces only that step (it still runs the state over all L),
  /// and only that step goes through out_proj. A one-member block also takes (B, L, d_model).
  torch::Tensor forward(const torch::Tensor& x, bool last_only = false);

  /// Zero state for `batch` sequences of every member.
  MambaState initial_state(int64_t batch) const;
  /// One token x_t (P, B, d_model) -> (P, B, d_model), updating `state`. Plain ATen ops; from a
  /// zero state, L calls reproduce forward()'s outputs step by step. A one-member block also takes
  /// (B, d_model).
  torch::Tensor step(const torch::Tensor& x_t, MambaState& state);

  int64_t d_inner() const { return d_inner_; }
  int64_t dt_rank() const { return dt_rank_; }
  int64_t members() const { return members_; }

  PopLinear in_proj{nullptr}, x_proj{nullptr}, dt_proj{nullptr}, out_proj{nullptr};
  CausalConv1d conv1d{nullptr};

 private:
  int64_t d_model_, d_inner_, d_state_, d_conv_, dt_rank_, members_;
  torch::Tensor A_log_, D_;  ///< (P, d_inner, d_state), (P, d_inner)
};
TORCH_MODULE(MambaBlock);

}  // namespace mdqn::models
