#pragma once
// Configuration of the Q-network: shared input embedding, temporal encoder, Q head. Each struct
// lists its fields once, in visit() (fields/field_visitor.h): YAML decoding and emitting
// (core/config_yaml_models.cpp), constructor checks and the docs table all walk that list.
// A default-constructed config is valid (the paper's highway preset shape).
#include <cstdint>
#include <string>
#include <vector>

#include "fields/field_visitor.h"
#include "models/encoders/encoder_options.h"

namespace mdqn::models {

/// Input embedding applied to every time step, shared by all encoder kinds.
struct EmbeddingConfig {
  /// "mlp" for vector observations, "nature_cnn" for (frames, 84, 84) uint8 pixels.
  std::string kind = "mlp";
  /// Hidden widths of the MLP before the projection to d_model (ReLU after each layer).
  std::vector<int64_t> hidden = {256};

  void visit(fields::FieldVisitor& v);
};

/// Whole Q-network: embedding -> encoder -> head.
struct QNetworkConfig {
  /// Temporal encoder kind: a name registered in models/encoders/kinds.def.
  std::string encoder = "mamba";
  int64_t d_model = 128;                ///< latent width produced by every encoder
  EmbeddingConfig embedding;
  std::vector<int64_t> head_hidden = {}; ///< hidden widths of the Q head MLP ({} = one Linear)
  bool dueling = false;
  /// The options of every registered kind (YAML: model.<kind>), whichever kind is chosen.
  EncoderOptionsMap encoders = default_encoder_options();

  /// The options of kind T (e.g. options<MambaConfig>().d_state).
  template <class T>
  T& options() {
    auto it = encoders.find(T::kKind);
    if (it == encoders.end()) it = encoders.emplace(T::kKind, EncoderOptions::of(T{})).first;
    return it->second.template as<T>();
  }
  template <class T>
  const T& options() const {
    auto it = encoders.find(T::kKind);
    if (it == encoders.end()) {
      static const T defaults{};
      return defaults;
    }
    return it->second.template as<T>();
  }

  /// The field list of the whole `model` section, every registered kind's options included.
  void visit(fields::FieldVisitor& v);
};

}  // namespace mdqn::models
