// The GRU encoder: a population GRU (the input projection of all steps in one batched GEMM, then
// one GEMM per step), its TorchScript emitter and its registration.
#include "models/encoders/gru.h"

#include <cmath>
#include <string>

#include "fields/field_check.h"
#include "models/encoders/encoder_kind.h"
#include "models/export/script_writer.h"

namespace mdqn::models {

void GruConfig::visit(fields::FieldVisitor& v, const QNetworkConfig&) {
  v.field("hidden", hidden, fields::int_range(0, 65536), "GRU width (0 = d_model; else a Linear maps it to d_model)");
  v.field("num_layers", num_layers, fields::int_range(1, 64), "stacked GRU layers");
}

PopGruImpl::PopGruImpl(int64_t members, int64_t input_size, int64_t hidden, int64_t num_layers)
    : members_(members), input_size_(input_size), hidden_(hidden), num_layers_(num_layers) {
  torch::NoGradGuard no_grad;
  const double bound = 1.0 / std::sqrt(static_cast<double>(hidden));
  for (int64_t l = 0; l < num_layers; ++l) {
    const std::string k = std::to_string(l);
    const int64_t in = l == 0 ? input_size : hidden;
    w_ih_.push_back(register_parameter("weight_ih_l" + k, torch::empty({members, 3 * hidden, in})));
    w_hh_.push_back(register_parameter("weight_hh_l" + k, torch::empty({members, 3 * hidden, hidden})));
    b_ih_.push_back(register_parameter("bias_ih_l" + k, torch::empty({members, 3 * hidden})));
    b_hh_.push_back(register_parameter("bias_hh_l" + k, torch::empty({members, 3 * hidden})));
    for (torch::Tensor* t : {&w_ih_.back(), &w_hh_.back(), &b_ih_.back(), &b_hh_.back()}) t->uniform_(-bound, bound);
  }
}

torch::Tensor PopGruImpl::run_layer(int64_t layer, const torch::Tensor& x, bool all_steps) {
  const int64_t P = members_, B = x.size(1), T = x.size(2), H = hidden_, in = x.size(3);
  // x W_ih^T + b_ih for every step at once: (P, B, T, 3H). b_hh stays apart: r gates its n part.
  const torch::Tensor xg =
      torch::baddbmm(b_ih_[layer].unsqueeze(1), x.reshape({P, B * T, in}), w_ih_[layer].transpose(1, 2)).view({P, B, T, 3 * H});
  const torch::Tensor w_hh_t = w_hh_[layer].transpose(1, 2);
  const torch::Tensor b_hh = b_hh_[layer].unsqueeze(1);  // (P, 1, 3H)
  torch::Tensor h;
  std::vector<torch::Tensor> steps;
  for (int64_t t = 0; t < T; ++t) {
    // The zero initial state contributes only b_hh at t = 0: its GEMM is skipped.
    const torch::Tensor hg = t == 0 ? b_hh.expand({P, B, 3 * H}) : torch::baddbmm(b_hh, h, w_hh_t);
    const std::vector<torch::Tensor> xs = xg.select(2, t).chunk(3, 2), hs = hg.chunk(3, 2);  // r, z, n
    const torch::Tensor r = torch::sigmoid(xs[0] + hs[0]), z = torch::sigmoid(xs[1] + hs[1]);
    const torch::Tensor n = torch::tanh(xs[2] + r * hs[2]);
    h = t == 0 ? (1 - z) * n : (1 - z) * n + z * h;
    if (all_steps) steps.push_back(h);
  }
  return all_steps ? torch::stack(steps, 2) : h;
}

torch::Tensor PopGruImpl::forward_last(const torch::Tensor& x) {
  TORCH_CHECK(x.dim() == 4 && x.size(0) == members_ && x.size(3) == input_size_ && x.size(2) >= 1,
              "GRU: input must have shape (P = ", members_, ", B, T >= 1, ", input_size_, "), got ", x.sizes());
  torch::Tensor y = x;
  for (int64_t l = 0; l < num_layers_; ++l) y = run_layer(l, y, /*all_steps=*/l + 1 < num_layers_);
  return y;
}

GruEncoderImpl::GruEncoderImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t sequence_length,
                               int64_t members)
    : EncoderImpl(cfg, std::move(obs_shape), sequence_length, members) {
  const GruConfig& o = cfg.options<GruConfig>();
  fields::check_fields(o, "model.gru", cfg);
  const int64_t hidden = o.hidden > 0 ? o.hidden : cfg.d_model;
  gru_ = register_module("gru", PopGru(members, cfg.d_model, hidden, o.num_layers));
  if (hidden != cfg.d_model) proj_ = register_module("proj", PopLinear(members, hidden, cfg.d_model));
}

torch::Tensor GruEncoderImpl::encode(const torch::Tensor& emb) {
  const torch::Tensor last = gru_->forward_last(emb);  // (P, B, hidden), zero initial state
  return proj_ ? proj_->forward(last) : last;
}

namespace {

void emit_gru(ScriptWriter& w, const QNetworkImpl& net) {
  const int64_t layers = net.config().options<GruConfig>().num_layers;
  const int64_t hidden = w.tensor("encoder.gru.weight_hh_l0").size(1);
  std::string weights;
  for (int64_t l = 0; l < layers; ++l)
    for (const char* k : {"weight_ih_l", "weight_hh_l", "bias_ih_l", "bias_hh_l"})
      weights += (weights.empty() ? "" : ", ") + w.p("encoder.gru." + std::string(k) + std::to_string(l));
  w.line(0, "def encode(self, e: Tensor) -> Tensor:");
  w.line(1, "h0 = torch.zeros([" + std::to_string(layers) + ", e.size(0), " + std::to_string(hidden) +
                "], dtype=e.dtype, device=e.device)");
  // aten::gru(input, hx, params, has_biases, num_layers, dropout, train, bidirectional, batch_first).
  w.line(1, "out = torch.gru(e, h0, [" + weights + "], True, " + std::to_string(layers) + ", 0.0, False, False, True)[0]");
  w.line(1, "last = out.select(1, out.size(1) - 1)");
  if (w.has("encoder.proj.weight"))
    w.line(1, "last = torch.linear(last, " + w.p("encoder.proj.weight") + ", " + w.opt("encoder.proj.bias") + ")");
  w.line(1, "return last");
}

}  // namespace

EncoderKind gru_encoder_kind() {
  EncoderKind k;
  k.name = "gru";
  k.display_name = "GRU-DQN";
  k.summary = "DRQN-style GRU, zero initial state per sequence";
  k.plot_color = "tab:brown";
  k.default_options = [] { return EncoderOptions::of(GruConfig{}); };
  k.make = [](const QNetworkConfig& cfg, const std::vector<int64_t>& obs_shape, int64_t T, int64_t members) {
    return std::make_shared<GruEncoderImpl>(cfg, obs_shape, T, members);
  };
  k.emit_torchscript = emit_gru;
  return k;
}

}  // namespace mdqn::models
