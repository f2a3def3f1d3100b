#include <iostream>

#include "config/config_error.h"
#include "core/allocator.h"
#include "core/logging.h"
#include "experiments/cli/commands.h"

namespace mdqn::experiments {

std::map<std::string, std::string> parse_env_option_args(const std::vector<std::string>& args) {
  std::map<std::string, std::string> options;
  for (const auto& kv : args) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw std::invalid_argument("--option: expected KEY=VALUE, got '" + kv + "'");
    options[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  return options;
}

int run_cli(int argc, char** argv, const std::vector<AddCommand>& more) {
  core::tune_allocator();
  CLI::App app{"mdqn: deep Q-learning with sequence encoders (Mamba, LSTM, Transformer, DQN) in C++/LibTorch.\n"
               "Reproduces 'Latent Mamba-DQN' (Ryu, Sohn, Kim, Appl. Sci. 2025). See README.md and docs/."};
  app.require_subcommand(1);
  std::string level = "info";
  app.add_option("--log-level", level, "console log level: trace, debug, info, warn, error, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  int exit_code = kExitOk;
  add_version_command(app, exit_code);
  add_config_command(app, exit_code);
  add_rollout_command(app, exit_code);
  add_train_command(app, exit_code);
  add_sweep_command(app, exit_code);
  add_table_command(app, exit_code);
  add_rescore_command(app, exit_code);
  add_export_command(app, exit_code);
  add_eval_command(app, exit_code);
  for (const AddCommand add : more) add(app, exit_code);
  app.parse_complete_callback([&] { core::log::set_level(core::log::parse_level(level)); });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  } catch (const config::ConfigError& e) {
    std::cerr << e.what() << "\n";
    std::cerr << e.issues().size() << (e.issues().size() == 1 ? " problem" : " problems") << " found\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kExitFailure;
  }
  return exit_code;
}

}  // namespace mdqn::experiments
