// YAML <-> models::QNetworkConfig, through the config's own field list (models/model_config.cpp;
// each encoder kind's section from its options' list in models/encoders/).
#include "config/config_fields.h"
#include "core/experiment_config.h"

namespace mdqn::core {

using config::ConfigReader;
using config::decode_fields;
using config::emit_fields;

void decode(ConfigReader& r, models::QNetworkConfig& c) { decode_fields(r, c); }

void emit(YAML::Emitter& out, const models::QNetworkConfig& c) { emit_fields(out, c); }

}  // namespace mdqn::core
