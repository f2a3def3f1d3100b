#include "core/population_config.h"

#include <sstream>
#include <utility>
#include <stdexcept>

#include "core/experiment_config.h"

namespace mdqn::core {

std::string population_key(const ExperimentConfig& cfg) {
  ExperimentConfig k = cfg;
  k.run.name = "";
  k.run.out_dir = "";
  k.run.seed = 0;
  k.run.variant = "";
  k.agent.grad_clip = 0;
  k.replay.sampler = "";
  // Baselines never learn: any mix of fixed policies can step together.
  if (!k.run.baseline_policy.empty()) k.run.baseline_policy = "baseline";
  return to_yaml(k);
}

namespace {
// The first differing line of two YAML texts as "path.key: a vs b", the path from the enclosing
// keys of the lines above it (by indentation).
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream ia(a), ib(b);
  std::string la, lb;
  std::vector<std::pair<size_t, std::string>> path;  // (indent, key) of the open mappings
  while (std::getline(ia, la) && std::getline(ib, lb)) {
    const size_t indent = la.find_first_not_of(' ');
    if (indent == std::string::npos) continue;
    while (!path.empty() && path.back().first >= indent) path.pop_back();
    const std::string text = la.substr(indent);
    if (la != lb) {
      std::string where;
      for (const auto& p : path) where += p.second + ".";
      const size_t colon = lb.find(": ");
      return where + text + " vs " + (colon == std::string::npos ? lb.substr(indent) : lb.substr(colon + 2));
    }
    if (text.back() == ':') path.emplace_back(indent, text.substr(0, text.size() - 1));
  }
  return "the config";
}
}  // namespace

void check_population_compatible(const std::vector<ExperimentConfig>& configs) {
  if (configs.empty()) return;
  const std::string first = population_key(configs[0]);
  for (size_t i = 1; i < configs.size(); ++i) {
    const std::string key = population_key(configs[i]);
    if (key != first)
      throw std::invalid_argument("runs '" + configs[0].run.name + "' and '" + configs[i].run.name +
                                  "' cannot train in one population: they differ in " + first_difference(first, key) +
                                  " (a population's runs may differ only in run.seed, agent.grad_clip and "
                                  "replay.sampler)");
  }
}

}  // namespace mdqn::core
