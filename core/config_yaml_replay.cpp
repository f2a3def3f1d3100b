// YAML <-> replay::ReplayConfig, through the config's own field list (replay/replay_config.cpp).
#include "core/config_fields.h"
#include "core/experiment_config.h"

namespace mdqn::core {

void decode(ConfigReader& r, replay::ReplayConfig& c) { decode_fields(r, c); }

void emit(YAML::Emitter& out, const replay::ReplayConfig& c) { emit_fields(out, c); }

}  // namespace mdqn::core
