// YAML <-> replay::ReplayConfig, through the config's own field list (replay/replay_config.cpp).
#include "config/config_fields.h"
#include "core/experiment_config.h"

namespace mdqn::core {

using config::ConfigReader;
using config::decode_fields;
using config::emit_fields;

void decode(ConfigReader& r, replay::ReplayConfig& c) { decode_fields(r, c); }

void emit(YAML::Emitter& out, const replay::ReplayConfig& c) { emit_fields(out, c); }

}  // namespace mdqn::core
