// The LSTM encoder, its TorchScript emitter and its registration.
#include "models/encoders/lstm.h"

#include "fields/field_check.h"
#include "models/encoders/encoder_kind.h"
#include "models/export/script_writer.h"

namespace mdqn::models {

void LstmConfig::visit(fields::FieldVisitor& v, const QNetworkConfig&) {
  v.field("hidden", hidden, fields::int_range(0, 65536), "LSTM width (0 = d_model; else a Linear maps it to d_model)");
  v.field("num_layers", num_layers, fields::int_range(1, 64), "stacked LSTM layers");
}

LstmEncoderImpl::LstmEncoderImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length,
                                 int64_t members)
    : EncoderImpl(cfg, std::move(obs_shape), sequence_length, members) {
  const LstmConfig& o = cfg.options<LstmConfig>();
  fields::check_fields(o, "model.lstm", cfg);
  const int64_t hidden = o.hidden > 0 ? o.hidden : cfg.d_model;
  lstm_ = register_module("lstm", PopLstm(members, cfg.d_model, hidden, o.num_layers));
  if (hidden != cfg.d_model) proj_ = register_module("proj", PopLinear(members, hidden, cfg.d_model));
}

torch::Tensor LstmEncoderImpl::encode(const torch::Tensor& emb) {
  const torch::Tensor last = lstm_->forward_last(emb);  // (P, B, hidden), zero initial state
  return proj_ ? proj_->forward(last) : last;
}

namespace {
void emit_lstm(ScriptWriter& w, const QNetworkImpl& net) {
  const auto& cfg = net.config();
  const int64_t layers = cfg.options<LstmConfig>().num_layers;
  const int64_t hidden = w.tensor("encoder.lstm.weight_hh_l0").size(1);
  std::string weights;
  for (int64_t l = 0; l < layers; ++l)
    for (const char* k : {"weight_ih_l", "weight_hh_l", "bias_ih_l", "bias_hh_l"})
      weights += (weights.empty() ? "" : ", ") + w.p("encoder.lstm." + std::string(k) + std::to_string(l));
  w.line(0, "def encode(self, e: Tensor) -> Tensor:");
  w.line(1, "h0 = torch.zeros([" + std::to_string(layers) + ", e.size(0), " + std::to_string(hidden) +
                "], dtype=e.dtype, device=e.device)");
  // Zero initial state, batch_first, eval mode: the arguments LibTorch's nn::LSTM passes to aten::lstm.
  w.line(1, "out = torch.lstm(e, [h0, h0], [" + weights + "], True, " + std::to_string(layers) +
                ", 0.0, False, False, True)[0]");
  w.line(1, "last = out.select(1, out.size(1) - 1)");
  if (w.has("encoder.proj.weight"))
    w.line(1, "last = torch.linear(last, " + w.p("encoder.proj.weight") + ", " + w.opt("encoder.proj.bias") + ")");
  w.line(1, "return last");
}

}  // namespace

EncoderKind lstm_encoder_kind() {
  EncoderKind k;
  k.name = "lstm";
  k.display_name = "LSTM-DQN";
  k.summary = "DRQN-style LSTM, zero initial state per sequence";
  k.plot_color = "tab:blue";
  k.default_options = [] { return EncoderOptions::of(LstmConfig{}); };
  k.make = [](const QNetworkConfig& cfg, const std::vector<int64_t>& obs_shape, int64_t T, int64_t members) {
    return std::make_shared<LstmEncoderImpl>(cfg, obs_shape, T, members);
  };
  k.emit_torchscript = emit_lstm;
  return k;
}

}  // namespace mdqn::models
