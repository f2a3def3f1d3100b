#pragma once
// DRQN-style LSTM encoder (`model.encoder: lstm`): zero initial state per sequence, the output of
// the last step; a Linear maps lstm.hidden to d_model when they differ.
#include "models/encoder.h"
#include "models/lstm.h"
#include "models/population_layers.h"

namespace mdqn::models {

/// The `model.lstm` section.
struct LstmConfig {
  static constexpr const char* kKind = "lstm";
  int64_t hidden = 0;       ///< 0 = d_model
  int64_t num_layers = 1;
  void visit(fields::FieldVisitor& v, const QNetworkConfig& net);
};

class LstmEncoderImpl : public EncoderImpl {
 public:
  LstmEncoderImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length, int64_t members);

 protected:
  torch::Tensor encode(const torch::Tensor& emb) override;

 private:
  PopLstm lstm_{nullptr};
  PopLinear proj_{nullptr};
};

}  // namespace mdqn::models
