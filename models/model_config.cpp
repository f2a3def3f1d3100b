// The field lists of the network config (model_config.h).
#include "models/model_config.h"

#include "models/encoders/encoder_kind.h"

namespace mdqn::models {

void EmbeddingConfig::visit(fields::FieldVisitor& v) {
  v.choice("kind", kind, {"mlp", "nature_cnn"}, "`mlp` for vector observations, `nature_cnn` for (frames, 84, 84) pixels");
  v.list("hidden", hidden, fields::at_least(1), "hidden widths of the MLP embedding (ReLU after each)");
}

void QNetworkConfig::visit(fields::FieldVisitor& v) {
  v.choice("encoder", encoder, encoder_names(), "temporal encoder kind");
  v.field("d_model", d_model, fields::int_range(1, 65536), "latent width produced by every encoder");
  v.list("head_hidden", head_hidden, fields::at_least(1), "hidden widths of the Q head MLP (`[]` = one Linear)");
  v.field("dueling", dueling, "dueling Q head (value + advantage)");
  v.section("embedding", [this](fields::FieldVisitor& e) { embedding.visit(e); }, "input embedding");
  for (const auto& kind : encoder_kinds()) {
    if (!kind.default_options) continue;
    auto it = encoders.find(kind.name);
    if (it == encoders.end()) it = encoders.emplace(kind.name, kind.default_options()).first;
    EncoderOptions& options = it->second;
    v.section(kind.name.c_str(), [this, &options](fields::FieldVisitor& s) { options.visit(s, *this); },
              kind.summary.c_str());
  }
}

}  // namespace mdqn::models
