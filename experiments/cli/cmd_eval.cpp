// `mdqn eval --policy policy.pt [--env ID] --episodes N --seed S [--video out.mp4]`.
#include <iostream>

#include "experiments/cli/commands.h"
#include "experiments/eval/policy_eval.h"

namespace mdqn::experiments {

void add_eval_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("eval", "Run an exported policy (mdqn export) greedily with its sequence window and "
                                         "print return statistics; --video writes an MP4 of the episodes");
  static PolicyEvalOptions options;
  static std::vector<std::string> env_options;
  cmd->add_option("--policy", options.policy_path, "TorchScript policy written by mdqn export")->required();
  cmd->add_option("--env", options.env_id, "env id (default: the env the policy was trained on)");
  cmd->add_option("--episodes", options.episodes, "number of episodes (>= 1, default 10)");
  cmd->add_option("--seed", options.seed, "episode k resets with seed + k (default 0)");
  cmd->add_option("--video", options.video_path, "write an MP4 of all episodes here (needs OpenCV and an env render)");
  cmd->add_option("--fps", options.fps, "video frame rate (default 15)");
  cmd->add_option("--option", env_options,
                  "env option KEY=VALUE (repeatable); when given, replaces the options stored in the policy");
  cmd->callback([&exit_code] {
    for (const auto& [key, value] : parse_env_option_args(env_options)) {
      options.env_options[key] = value;
      options.env_options_given = true;
    }
    const PolicyEvalResult r = run_policy_eval(options);
    std::cout << format_policy_eval(options, r);
    exit_code = kExitOk;
  });
}

}  // namespace mdqn::experiments
