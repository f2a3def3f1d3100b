#include "experiments/sweep/run_filter.h"

#include <algorithm>
#include <cstdlib>
#include <map>
#include <set>
#include <stdexcept>

#include "core/run_labels.h"
#include "experiments/sweep/populations.h"

namespace mdqn::experiments {

namespace {
const std::vector<std::string> kKeys = {"model", "variant", "clip", "seed"};

struct Filter {
  std::vector<std::string> values;
  std::vector<std::string> args;  ///< the --only arguments that gave them, for messages
};

std::string joined(const std::vector<std::string>& v, const std::string& sep) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : sep) + s;
  return out;
}

const std::string& field(const RunCoordinates& c, const std::string& key) {
  if (key == "model") return c.model;
  if (key == "variant") return c.variant;
  if (key == "clip") return c.clip;
  return c.seed;
}

std::optional<double> number(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) return std::nullopt;
  return x;
}

// The baseline policy a model spells, as a run name writes it (constant-2, the file-safe constant:2 of
// place_run in experiments/sweep/sweep_spec.cpp) or as a config does; nullopt for a learned model.
std::optional<core::BaselinePolicy> baseline_of(const std::string& model) {
  std::string m = model;
  std::replace(m.begin(), m.end(), '-', ':');
  return core::as_baseline_policy(m);
}

// Whether the run's `have` (from its name) matches the --only value `want`.
bool matches(const std::string& key, const std::string& want, const std::string& have) {
  if (key == "model") {
    const std::optional<core::BaselinePolicy> run_policy = baseline_of(have);
    if (want == "constant") return run_policy && run_policy->kind == core::BaselinePolicy::Kind::kConstant;
    if (const std::optional<core::BaselinePolicy> wanted = baseline_of(want)) return run_policy == wanted;
    return have == want;
  }
  if (key == "clip" || key == "seed") {
    const auto a = number(want), b = number(have);
    return a && b && *a == *b;
  }
  return have == want;
}

std::map<std::string, Filter> parse(const std::vector<std::string>& args) {
  std::map<std::string, Filter> filters;
  for (const std::string& arg : args) {
    const std::string where = "--only " + arg + ": ";
    const auto eq = arg.find('=');
    if (eq == std::string::npos || eq == 0)
      throw std::invalid_argument(where + "expected KEY=V1,V2 with KEY one of " + joined(kKeys, ", "));
    const std::string key = arg.substr(0, eq);
    if (std::find(kKeys.begin(), kKeys.end(), key) == kKeys.end())
      throw std::invalid_argument(where + "unknown key '" + key + "'; expected one of " + joined(kKeys, ", "));
    Filter& f = filters[key];
    f.args.push_back(arg);
    std::string rest = arg.substr(eq + 1);
    for (size_t start = 0;;) {
      const size_t comma = rest.find(',', start);
      const std::string v = rest.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
      if (v.empty()) throw std::invalid_argument(where + "expected non-empty values separated by commas");
      if ((key == "clip" || key == "seed") && !number(v))
        throw std::invalid_argument(where + "expected " + (key == "clip" ? "numbers" : "integers") + ", got '" + v +
                                    "'");
      f.values.push_back(v);
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  return filters;
}
}  // namespace

std::optional<RunCoordinates> run_coordinates(const std::string& name) {
  std::vector<std::string> parts;
  for (size_t start = 0;;) {
    const size_t sep = name.find("__", start);
    parts.push_back(name.substr(start, sep == std::string::npos ? std::string::npos : sep - start));
    if (sep == std::string::npos) break;
    start = sep + 2;
  }
  if (parts.size() < 5) return std::nullopt;
  const size_t n = parts.size();
  const std::string& clip = parts[n - 2];
  const std::string& seed = parts[n - 1];
  if (clip.rfind("clip", 0) != 0 || seed.rfind("seed", 0) != 0) return std::nullopt;
  return RunCoordinates{parts[n - 4], parts[n - 3], clip.substr(4), seed.substr(4)};
}

SweepPlan select_runs(const SweepPlan& plan, const std::vector<std::string>& only_args, int64_t max_population) {
  if (only_args.empty()) return plan;
  const std::map<std::string, Filter> filters = parse(only_args);
  std::vector<std::optional<RunCoordinates>> coords;
  for (const PlanRun& r : plan.runs) coords.push_back(run_coordinates(r.name));
  // Every value must name something in the sweep: a typo must not silently select less.
  // Named copies, not structured bindings: C++17 lambdas cannot capture those (clang refuses).
  for (const auto& entry : filters) {
    const std::string& key = entry.first;
    const Filter& f = entry.second;
    for (const std::string& v : f.values) {
      const bool any = std::any_of(coords.begin(), coords.end(),
                                   [&](const auto& c) { return c && matches(key, v, field(*c, key)); });
      if (any) continue;
      std::set<std::string> have;
      for (const auto& c : coords)
        if (c) have.insert(field(*c, key));
      throw std::invalid_argument("--only " + joined(f.args, " --only ") + ": no run of sweep " + plan.sweep + " has " +
                                  key + " '" + v + "' (its " + key +
                                  "s: " + joined(std::vector<std::string>(have.begin(), have.end()), ", ") + ")");
    }
  }
  SweepPlan out = plan;
  out.runs.clear();
  out.populations.clear();
  for (size_t i = 0; i < plan.runs.size(); ++i) {
    if (!coords[i]) continue;
    bool all = true;
    for (const auto& entry : filters) {
      const std::string& key = entry.first;
      all = all && std::any_of(entry.second.values.begin(), entry.second.values.end(),
                               [&](const std::string& v) { return matches(key, v, field(*coords[i], key)); });
    }
    if (all) out.runs.push_back(plan.runs[i]);
  }
  if (out.runs.empty())
    throw std::invalid_argument("--only " + joined(only_args, " --only ") + ": no run of sweep " + plan.sweep +
                                " matches all of them");
  std::vector<size_t> all(out.runs.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  out.populations = group_populations(out, all, max_population);
  return out;
}

}  // namespace mdqn::experiments
