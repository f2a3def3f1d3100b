#include "core/experiment_config.h"

#include "config/config_fields.h"

#include "envs/registry.h"

namespace mdqn::core {

using config::ConfigError;
using config::ConfigIssue;
using config::ConfigLayer;
using config::ConfigReader;
using config::decode_fields;
using config::emit_fields;
using config::load_config_layers;
using config::parse_override;

void decode(ConfigReader& r, AgentConfig& c) { decode_fields(r, c); }

void decode(ConfigReader& r, RunConfig& c) { decode_fields(r, c); }

void decode(ConfigReader& r, EnvSection& c) {
  r.read("id", c.id);
  ConfigReader opts = r.child("options");
  for (const std::string& key : opts.keys())
    if (auto text = opts.scalar_text(key)) c.options[key] = *text;
  // Options are validated by the env itself (its upstream names and ranges); map its issues back
  // to the lines they came from.
  try {
    envs::make(c.id, c.options);
  } catch (const envs::EnvOptionError& e) {
    for (const auto& issue : e.issues()) opts.add_issue(issue.key, issue.message);
  } catch (const std::invalid_argument& e) {
    r.add_issue("id", e.what());
  }
}

ExperimentConfig decode_experiment(const std::vector<ConfigLayer>& layers) {
  ExperimentConfig cfg;
  ConfigReader root(layers);
  {
    ConfigReader r = root.child("run");
    decode(r, cfg.run);
    r.finish();
  }
  {
    ConfigReader r = root.child("env");
    decode(r, cfg.env);
    r.finish();
  }
  {
    ConfigReader r = root.child("model");
    decode(r, cfg.model);
    r.finish();
  }
  {
    ConfigReader r = root.child("replay");
    decode(r, cfg.replay);
    r.finish();
  }
  {
    ConfigReader r = root.child("agent");
    decode(r, cfg.agent);
    // The one rule across sections; each section's own rules sit in its field list.
    if (cfg.agent.batch_size > cfg.replay.capacity)
      r.add_issue("batch_size", "expected batch_size <= replay.capacity (" + std::to_string(cfg.replay.capacity) +
                                    "), got " + std::to_string(cfg.agent.batch_size));
    r.finish();
  }
  root.finish();
  root.throw_if_issues();
  return cfg;
}

ExperimentConfig load_experiment(const std::string& file, const std::vector<std::string>& overrides) {
  std::vector<ConfigLayer> layers = load_config_layers(file);
  std::vector<ConfigIssue> issues;
  for (const auto& o : overrides) {
    try {
      layers.push_back(parse_override(o));
    } catch (const ConfigError& e) {
      issues.insert(issues.end(), e.issues().begin(), e.issues().end());
    }
  }
  if (!issues.empty()) throw ConfigError(issues);
  return decode_experiment(layers);
}

std::string to_yaml(const ExperimentConfig& c) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "run" << YAML::Value;
  emit_fields(out, c.run);
  out << YAML::Key << "env" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "id" << YAML::Value << c.env.id;
  out << YAML::Key << "options" << YAML::Value << YAML::BeginMap;
  for (const auto& kv : c.env.options) out << YAML::Key << kv.first << YAML::Value << kv.second;
  out << YAML::EndMap << YAML::EndMap;
  out << YAML::Key << "model" << YAML::Value;
  emit(out, c.model);
  out << YAML::Key << "replay" << YAML::Value;
  emit(out, c.replay);
  out << YAML::Key << "agent" << YAML::Value;
  emit_fields(out, c.agent);
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace mdqn::core
