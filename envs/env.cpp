#include "envs/env.h"

namespace mdqn::envs {

std::vector<std::string> Env::action_names() const {
  std::vector<std::string> names;
  for (int64_t a = 0; a < num_actions(); ++a) names.push_back(std::to_string(a));
  return names;
}

RgbImage Env::render_rgb_image() const {
  throw std::logic_error(id() + " has no RGB render");
}

int64_t Env::heuristic_action(const std::vector<float>&) const {
  throw std::logic_error(id() + " provides no heuristic controller");
}

namespace {
std::string join(const std::string& env_id, const std::vector<OptionIssue>& issues) {
  std::string s = env_id + " options:";
  for (const auto& i : issues) s += "\n  " + i.key + ": " + i.message;
  return s;
}
}  // namespace

EnvOptionError::EnvOptionError(const std::string& env_id, std::vector<OptionIssue> issues)
    : std::invalid_argument(join(env_id, issues)), issues_(std::move(issues)) {}

void check_action(const std::string& env_id, int64_t action, int64_t num_actions) {
  if (action < 0 || action >= num_actions)
    throw std::invalid_argument(env_id + ": invalid action " + std::to_string(action) + ", expected an integer in [0, " +
                                std::to_string(num_actions - 1) + "]");
}

}  // namespace mdqn::envs
