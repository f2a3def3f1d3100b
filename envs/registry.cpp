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
// One entry per id: the factory from upstream-named options, and the option list over the id's
// defaults (parsed from no options, so id-dependent defaults show as they are).
struct Entry {
  std::function<std::unique_ptr<Env>(const EnvOptions&)> make;
  std::function<void(fields::FieldVisitor&)> visit_defaults;
};

template <class Options>
std::function<void(fields::FieldVisitor&)> defaults_of(std::function<Options()> parse_defaults) {
  return [parse_defaults](fields::FieldVisitor& v) {
    Options o = parse_defaults();
    o.visit(v);
  };
}

// One line per env; the env headers are included above as envs land.
const std::map<std::string, Entry>& entries() {
  static const std::map<std::string, Entry> table = {
      {"highway-fast-v0",
       {[](const EnvOptions& o) { return std::make_unique<highway::HighwayEnv>(highway::highway_config_from_options(o)); },
        defaults_of<highway::HighwayConfig>([] { return highway::HighwayConfig{}; })}},
      {"LunarLander-v3", {[](const EnvOptions& o) { return std::make_unique<LunarLander>(parse_lunar_lander_options(o)); },
                          defaults_of<LunarLanderOptions>([] { return LunarLanderOptions{}; })}},
      {"CartPole-v1", {[](const EnvOptions& o) { return std::make_unique<CartPole>(parse_cartpole_options(o)); },
                       defaults_of<CartPoleOptions>([] { return CartPoleOptions{}; })}},
#ifdef MDQN_HAVE_ALE  // a configured ALE backend (cmake/Ale.cmake); else these ids are unknown
      {"ALE/Pong-v5", {[](const EnvOptions& o) { return std::make_unique<AtariEnv>(parse_atari_options("ALE/Pong-v5", o)); },
                       defaults_of<AtariOptions>([] { return parse_atari_options("ALE/Pong-v5", {}); })}},
      {"PongNoFrameskip-v4",
       {[](const EnvOptions& o) { return std::make_unique<AtariEnv>(parse_atari_options("PongNoFrameskip-v4", o)); },
        defaults_of<AtariOptions>([] { return parse_atari_options("PongNoFrameskip-v4", {}); })}},
#endif
  };
  return table;
}

const Entry& entry(const std::string& id) {
  const auto& table = entries();
  auto it = table.find(id);
  if (it == table.end()) {
    std::string known;
    for (const auto& kv : table) known += (known.empty() ? "" : ", ") + kv.first;
    throw std::invalid_argument("unknown env id '" + id + "'; registered ids: " + (known.empty() ? "(none)" : known));
  }
  return it->second;
}
}  // namespace

std::unique_ptr<Env> make(const std::string& id, const EnvOptions& options) { return entry(id).make(options); }

std::vector<std::string> registered_ids() {
  std::vector<std::string> ids;
  for (const auto& kv : entries()) ids.push_back(kv.first);
  return ids;
}

void visit_default_options(const std::string& id, fields::FieldVisitor& visitor) { entry(id).visit_defaults(visitor); }

std::string atari_backend() {
#ifdef MDQN_HAVE_ALE
  return atari::ale_backend_name();
#else
  return "not built: ALE/Pong-v5 not registered (the configure summary's `ALE (Pong)` line says why)";
#endif
}

}  // namespace mdqn::envs
