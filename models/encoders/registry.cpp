// The encoder registry: the kinds listed in kinds.def, each defined in its own file.
#include <stdexcept>

#include "models/encoders/encoder_kind.h"

namespace mdqn::models {

#define MDQN_ENCODER(x) EncoderKind x##_encoder_kind();
#include "models/encoders/kinds.def"
#undef MDQN_ENCODER

const std::vector<EncoderKind>& encoder_kinds() {
  static const std::vector<EncoderKind> kinds = {
#define MDQN_ENCODER(x) x##_encoder_kind(),
#include "models/encoders/kinds.def"
#undef MDQN_ENCODER
  };
  return kinds;
}

const EncoderKind& encoder_kind(const std::string& name) {
  for (const auto& k : encoder_kinds())
    if (k.name == name) return k;
  std::string all;
  for (const auto& n : encoder_names()) all += (all.empty() ? "" : ", ") + n;
  throw std::invalid_argument("model.encoder must be one of " + all + "; got '" + name + "'");
}

std::vector<std::string> encoder_names() {
  std::vector<std::string> names;
  for (const auto& k : encoder_kinds()) names.push_back(k.name);
  return names;
}

EncoderOptionsMap default_encoder_options() {
  EncoderOptionsMap out;
  for (const auto& k : encoder_kinds())
    if (k.default_options) out.emplace(k.name, k.default_options());
  return out;
}

}  // namespace mdqn::models
