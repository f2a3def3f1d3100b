// `mdqn rollout`: scripted-policy episodes on any registered env, with return/length statistics.
#include <iostream>

#include "envs/registry.h"
#include "experiments/cli/commands.h"
#include "experiments/rollout/rollout.h"

namespace mdqn::experiments {

void add_rollout_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("rollout", "Run a scripted policy (random, noop, constant:K, heuristic) on an env "
                                            "and print mean/std/min/max of episode returns and lengths");
  static RolloutOptions options;
  static std::string out;
  static std::vector<std::string> env_options;
  std::string ids;
  for (const auto& id : envs::registered_ids()) ids += (ids.empty() ? "" : ", ") + id;
  cmd->add_option("--env", options.env_id, "env id (registered: " + ids + ")")->required();
  cmd->add_option("--policy", options.policy, "random | noop | constant:K | heuristic (envs that provide one)");
  cmd->add_option("--episodes", options.episodes, "number of episodes (>= 1)");
  cmd->add_option("--seed", options.seed, "episode k resets with seed + k; the random policy's generator uses seed");
  cmd->add_option("--out", out, "also write one CSV row per episode to this file");
  cmd->add_option("--option", env_options, "env option KEY=VALUE with upstream names (repeatable)");
  cmd->callback([&exit_code] {
    for (const auto& [key, value] : parse_env_option_args(env_options)) options.env_options[key] = value;
    const RolloutResult r = run_rollout(options);
    std::cout << format_rollout(options, r);
    if (!out.empty()) {
      write_rollout_csv(out, r);
      std::cout << "wrote " << out << "\n";
    }
    exit_code = kExitOk;
  });
}

}  // namespace mdqn::experiments
