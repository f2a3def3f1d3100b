#pragma once
// Env options (EnvOptions, scalar texts: envs/env.h) read by the config reader
// (config/config_reader.h), so an option's types, ranges, unknown-key rejection and messages are
// those of a config file's keys. An env turns its options into one layer, reads it with
// config::ConfigReader and ends with finish_options, which throws EnvOptionError.
#include <set>
#include <string>

#include "config/config_fields.h"
#include "config/config_reader.h"
#include "envs/env.h"
#include "fields/field_check.h"

namespace mdqn::envs {

/// The options as one config layer: each value's text parsed as YAML (a scalar or a flow list
/// such as "[20, 30]"), as a config file or `--set` would give it; an empty text is an empty
/// string. Keys in `number_lists` also take a plain "20,30" or "20 30" as the list [20, 30].
config::ConfigLayer options_layer(const std::string& env_id, const EnvOptions& options,
                                  const std::set<std::string>& number_lists = {});

/// Reports the keys `reader` never read as unknown, then throws EnvOptionError with every issue
/// (key and message; the config layer adds file:line) if there is any.
void finish_options(const std::string& env_id, const EnvOptions& options, config::ConfigReader& reader);

/// Reads `options` into `out` through out's own field list (`visit`), unknown keys refused; throws
/// EnvOptionError with every issue. `number_lists` as for options_layer.
template <class Options>
void read_options(const std::string& env_id, const EnvOptions& options, Options& out,
                  const std::set<std::string>& number_lists = {}) {
  config::ConfigReader reader({options_layer(env_id, options, number_lists)});
  config::decode_fields(reader, out);
  finish_options(env_id, options, reader);
}

/// The constructor check: `options` against its own field list (ranges and rules), so an env built
/// from a hand-made options struct refuses what the reader refuses; throws EnvOptionError.
template <class Options>
void check_options(const std::string& env_id, const Options& options) {
  std::vector<OptionIssue> issues;
  for (const auto& p : fields::field_problems(options)) issues.push_back({p.key, p.message});
  if (!issues.empty()) throw EnvOptionError(env_id, std::move(issues));
}

}  // namespace mdqn::envs
