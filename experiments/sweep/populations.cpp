#include "experiments/sweep/populations.h"

#include <map>
#include <stdexcept>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "config/config_reader.h"
#include "core/checkpoint.h"
#include "core/experiment_config.h"
#include "core/population_config.h"

namespace mdqn::experiments {

int64_t parse_population_flag(const std::string& flag) {
  if (flag == "auto") return kAutoPopulation;
  try {
    size_t used = 0;
    const long long n = std::stoll(flag, &used);
    if (used == flag.size() && n >= 1) return n;
  } catch (const std::exception&) {
  }
  throw std::invalid_argument("--population: expected auto, 1 or a population size N >= 1, got '" + flag + "'");
}

int64_t auto_population_limit(const core::ExperimentConfig& cfg) {
  if (cfg.run.device != "cpu" || !cfg.run.baseline_policy.empty() || cfg.model.encoder == "dqn") return 0;
  return 1;
}

std::vector<std::vector<size_t>> group_populations(const SweepPlan& plan, const std::vector<size_t>& todo,
                                                   int64_t max_size) {
  // Key -> the group being filled; full groups are closed and a new one opened.
  std::map<std::string, size_t> open;
  std::vector<std::vector<size_t>> groups;
  for (size_t i : todo) {
    const PlanRun& run = plan.runs[i];
    const core::ExperimentConfig cfg =
        core::decode_experiment({config::ConfigLayer{run.name + " (plan)", YAML::Load(run.config_yaml)}});
    // An unreadable checkpoint state puts its run in a population of its own, whose `mdqn train`
    // then reports the damaged file; the other runs are not held up by it.
    std::string step;
    try {
      const std::vector<core::CheckpointFolder> folders = core::checkpoint_folders(run.dir);
      step = folders.empty() ? "none" : std::to_string(folders.front().step);
    } catch (const std::exception&) {
      step = "unreadable " + run.dir;
    }
    const std::string key = core::population_key(cfg) + "\n@step " + step;
    // Runs of one key share their config but the seed, clip and sampler, so they share this limit.
    const int64_t limit = max_size == kAutoPopulation ? auto_population_limit(cfg) : max_size;
    auto it = open.find(key);
    if (limit == 1 || it == open.end() || (limit > 0 && static_cast<int64_t>(groups[it->second].size()) >= limit)) {
      groups.push_back({});
      it = open.insert_or_assign(key, groups.size() - 1).first;
    }
    groups[it->second].push_back(i);
  }
  return groups;
}

}  // namespace mdqn::experiments
