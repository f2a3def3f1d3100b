#pragma once
// GRU encoder (`model.encoder: gru`), the DRQN-style recurrent baseline with a gated recurrent unit:
// zero initial state per sequence, the output of the last step; a Linear maps gru.hidden to d_model
// when they differ.
#include <torch/torch.h>

#include <cstdint>
#include <vector>

#include "models/encoder.h"
#include "models/population_layers.h"

namespace mdqn::models {

/// The `model.gru` section.
struct GruConfig {
  static constexpr const char* kKind = "gru";
  int64_t hidden = 0;       ///< 0 = d_model
  int64_t num_layers = 1;
  void visit(fields::FieldVisitor& v, const QNetworkConfig& net);
};

/// The GRU of P population members: torch::nn::GRU's maths, gate order (r, z, n) and parameter
/// names (weight_ih_l{k} (P, 3H, in), weight_hh_l{k} (P, 3H, H), bias_ih_l{k}, bias_hh_l{k} (P, 3H)),
/// batch first, zero initial state; every tensor U(-1/sqrt(H), 1/sqrt(H)) like torch::nn::GRU.
///   r = sigmoid(x W_ir + b_ir + h W_hr + b_hr),  z = sigmoid(x W_iz + b_iz + h W_hz + b_hz)
///   n = tanh(x W_in + b_in + r * (h W_hn + b_hn)),  h' = (1 - z) * n + z * h
class PopGruImpl : public torch::nn::Module {
 public:
  PopGruImpl(int64_t members, int64_t input_size, int64_t hidden, int64_t num_layers);
  /// x (P, B, T, input_size) -> the last layer's output at the last step, (P, B, hidden).
  torch::Tensor forward_last(const torch::Tensor& x);

 private:
  torch::Tensor run_layer(int64_t layer, const torch::Tensor& x, bool all_steps);

  int64_t members_, input_size_, hidden_, num_layers_;
  std::vector<torch::Tensor> w_ih_, w_hh_, b_ih_, b_hh_;
};
TORCH_MODULE(PopGru);

class GruEncoderImpl : public EncoderImpl {
 public:
  GruEncoderImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length, int64_t members);

 protected:
  torch::Tensor encode(const torch::Tensor& emb) override;

 private:
  PopGru gru_{nullptr};
  PopLinear proj_{nullptr};
};

}  // namespace mdqn::models
