#include "envs/registry.h"

#include <functional>
#include <map>
#include <stdexcept>

#ifdef MDQN_HAVE_ALE
#include "envs/atari/atari_env.h"
#endif
#include "envs/cartpole/cartpole.h"
#include "envs/highway/highway_env.h"
#include "envs/lunar_lander/lunar_lander.h"

namespace mdqn::envs {

namespace {
using Factory = std::function<std::unique_ptr<Env>(const EnvOptions&)>;

// One line per env; the env headers are included above as envs land.
const std::map<std::string, Factory>& factories() {
  static const std::map<std::string, Factory> table = {
      {"highway-fast-v0", [](const EnvOptions& o) { return std::make_unique<highway::HighwayEnv>(highway::highway_config_from_options(o)); }},
      {"LunarLander-v3", [](const EnvOptions& o) { return std::make_unique<LunarLander>(parse_lunar_lander_options(o)); }},
      {"CartPole-v1", [](const EnvOptions& o) { return std::make_unique<CartPole>(parse_cartpole_options(o)); }},
#ifdef MDQN_HAVE_ALE  // a configured ALE backend (cmake/Ale.cmake); else these ids are unknown
      {"ALE/Pong-v5", [](const EnvOptions& o) { return std::make_unique<AtariEnv>(parse_atari_options("ALE/Pong-v5", o)); }},
      {"PongNoFrameskip-v4", [](const EnvOptions& o) { return std::make_unique<AtariEnv>(parse_atari_options("PongNoFrameskip-v4", o)); }},
#endif
  };
  return table;
}
}  // namespace

std::unique_ptr<Env> make(const std::string& id, const EnvOptions& options) {
  const auto& table = factories();
  auto it = table.find(id);
  if (it == table.end()) {
    std::string known;
    for (const auto& kv : table) known += (known.empty() ? "" : ", ") + kv.first;
    throw std::invalid_argument("unknown env id '" + id + "'; registered ids: " + (known.empty() ? "(none)" : known));
  }
  return it->second(options);
}

std::vector<std::string> registered_ids() {
  std::vector<std::string> ids;
  for (const auto& kv : factories()) ids.push_back(kv.first);
  return ids;
}

}  // namespace mdqn::envs
