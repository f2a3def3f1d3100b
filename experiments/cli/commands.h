#pragma once
// Subcommand registration for the `mdqn` binary. Each add_* registers one subcommand (with its
// --help text) on the app; the callback runs the command and sets the exit code.
#include <map>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace mdqn::experiments {

/// Exit codes: 0 ok, 1 runtime failure, 2 bad input (config, arguments).
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;

void add_version_command(CLI::App& app, int& exit_code);
void add_config_command(CLI::App& app, int& exit_code);
/// `config fields` and `config encoders` (cmd_config_lists.cpp), under `mdqn config`.
void add_config_list_commands(CLI::App& config, int& exit_code);
/// The registered encoder kinds as JSON (`mdqn config encoders --json`, scripts/encoder_kinds.json).
std::string encoder_kinds_json();
/// The config sections that list their fields: run, env, model, replay, agent (`mdqn config fields`).
const std::vector<std::string>& field_sections();
/// One section's field table in Markdown (`mdqn config fields SECTION`); for env, the options of
/// `env_id`, or of every registered id under a heading when it is empty. Throws for other names.
std::string fields_markdown(const std::string& section, const std::string& env_id = "");
void add_rollout_command(CLI::App& app, int& exit_code);
void add_train_command(CLI::App& app, int& exit_code);
void add_sweep_command(CLI::App& app, int& exit_code);
void add_table_command(CLI::App& app, int& exit_code);
void add_rescore_command(CLI::App& app, int& exit_code);
void add_export_command(CLI::App& app, int& exit_code);
void add_eval_command(CLI::App& app, int& exit_code);

/// Parses repeated `--option KEY=VALUE` arguments into env options; a malformed one throws
/// std::invalid_argument naming it.
std::map<std::string, std::string> parse_env_option_args(const std::vector<std::string>& args);

/// Registers one more subcommand, as the add_* above do (e.g. add_bench_command of mdqn_bench,
/// experiments/bench/bench_command.h, which only the mdqn binary links).
using AddCommand = void (*)(CLI::App& app, int& exit_code);

/// Parses argv and runs the chosen subcommand; returns the process exit code. `more`: subcommands
/// of libraries mdqn_experiments does not link, registered after the built-in ones.
int run_cli(int argc, char** argv, const std::vector<AddCommand>& more = {});

}  // namespace mdqn::experiments
