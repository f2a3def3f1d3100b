// `mdqn config fields` and `mdqn config encoders`: what the registries and field lists hold, for
// the docs and for the plotting scripts (which read scripts/encoder_kinds.json, written by
// `mdqn config encoders --json`).
#include <iostream>
#include <stdexcept>
#include <string>

#include <yaml-cpp/yaml.h>

#include "core/agent_config.h"
#include "envs/registry.h"
#include "experiments/cli/commands.h"
#include "fields/field_docs.h"
#include "models/encoders/encoder_kind.h"
#include "models/model_config.h"
#include "replay/replay_config.h"

namespace mdqn::experiments {
// JSON through yaml-cpp: a flow mapping of double-quoted strings is JSON.
std::string encoder_kinds_json() {
  YAML::Emitter out;
  out << YAML::DoubleQuoted << YAML::Flow << YAML::BeginMap << YAML::Key << "encoders" << YAML::Value << YAML::Flow
      << YAML::BeginSeq;
  for (const auto& k : models::encoder_kinds()) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << k.name;
    out << YAML::Key << "display_name" << YAML::Value << k.display_name;
    out << YAML::Key << "plot_color" << YAML::Value << k.plot_color;
    out << YAML::Key << "summary" << YAML::Value << k.summary;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

const std::vector<std::string>& field_sections() {
  static const std::vector<std::string> names = {"run", "env", "model", "replay", "agent"};
  return names;
}

std::string fields_markdown(const std::string& section, const std::string& env_id) {
  if (section == "env") {
    if (env_id.empty()) {
      std::string all;
      for (const auto& id : envs::registered_ids()) all += (all.empty() ? "" : "\n") + ("### " + id + "\n") + fields_markdown("env", id);
      return all;
    }
    fields::FieldDocs docs("env.options");
    envs::visit_default_options(env_id, docs);
    return fields::FieldDocs::header() + docs.rows();
  }
  fields::FieldDocs docs(section);
  if (section == "run") {
    core::RunConfig defaults;
    defaults.visit(docs);
  } else if (section == "model") {
    models::QNetworkConfig defaults;
    defaults.visit(docs);
  } else if (section == "replay") {
    replay::ReplayConfig defaults;
    defaults.visit(docs);
  } else if (section == "agent") {
    core::AgentConfig defaults;
    defaults.visit(docs);
  } else {
    throw std::invalid_argument("unknown section '" + section + "'");
  }
  return fields::FieldDocs::header() + docs.rows();
}

void add_config_list_commands(CLI::App& config, int& exit_code) {
  auto* f = config.add_subcommand("fields", "Print a section's keys as a Markdown table (type, default, accepted "
                                            "values, meaning), from the same field list the config reader uses");
  static std::string section, env_id;
  f->add_option("section", section,
                "run, env, model, replay or agent (default: all five, each under a heading); env: the options of "
                "every registered env id, or of --id's")
      ->check(CLI::IsMember(field_sections()));
  f->add_option("--id", env_id, "with section env: only this env id's options")->check(CLI::IsMember(envs::registered_ids()));
  f->callback([&exit_code] {
    if (!env_id.empty() && section != "env") throw CLI::ValidationError("--id", "needs section env");
    if (!section.empty()) {
      std::cout << fields_markdown(section, env_id);
    } else {
      for (const auto& s : field_sections())
        std::cout << (s == "run" ? "" : "\n") << "## " << s << "\n" << fields_markdown(s, "");
    }
    exit_code = kExitOk;
  });
  auto* e = config.add_subcommand("encoders", "List the registered encoder kinds (model.encoder values) in table order");
  static bool json = false;
  e->add_flag("--json", json, "print JSON (scripts/encoder_kinds.json is this output)");
  e->callback([&exit_code] {
    if (json) {
      std::cout << encoder_kinds_json();
    } else {
      for (const auto& k : models::encoder_kinds())
        std::cout << k.name << std::string(k.name.size() < 12 ? 12 - k.name.size() : 1, ' ') << k.display_name
                  << std::string(k.display_name.size() < 17 ? 17 - k.display_name.size() : 1, ' ') << k.summary << "\n";
    }
    exit_code = kExitOk;
  });
}

}  // namespace mdqn::experiments
