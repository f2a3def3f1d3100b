#pragma once
// Loading an experiment config from YAML: includes, --set overrides, strict validation (all
// problems at once, file:line), and writing the fully resolved config back as YAML.
#include <string>
#include <vector>

#include "config/config_reader.h"
#include "core/agent_config.h"

namespace mdqn::core {

/// Loads FILE (with its includes) plus `overrides` ("key.path=value"), validates every section and
/// throws one config::ConfigError listing every problem. Env options are checked by constructing the env.
ExperimentConfig load_experiment(const std::string& file, const std::vector<std::string>& overrides = {});

/// Decodes an experiment from already-loaded layers (shared by load_experiment and the sweep runner).
ExperimentConfig decode_experiment(const std::vector<config::ConfigLayer>& layers);

/// The fully resolved config (every key, defaults included) as YAML text; loading it back gives the
/// same ExperimentConfig.
std::string to_yaml(const ExperimentConfig& config);

/// Section decoders (one per library, next to the reader; each records issues, never throws).
void decode(config::ConfigReader& r, models::QNetworkConfig& c);
void decode(config::ConfigReader& r, replay::ReplayConfig& c);
void decode(config::ConfigReader& r, AgentConfig& c);
void decode(config::ConfigReader& r, RunConfig& c);
void decode(config::ConfigReader& r, EnvSection& c);

/// YAML emitters of the same sections (the keys decode() reads, same names).
void emit(YAML::Emitter& out, const models::QNetworkConfig& c);
void emit(YAML::Emitter& out, const replay::ReplayConfig& c);

}  // namespace mdqn::core
