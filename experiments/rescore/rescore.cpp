#include "experiments/rescore/rescore.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "config/config_error.h"
#include "core/experiment_config.h"
#include "core/file_tree.h"
#include "experiments/tables/json_value.h"

namespace mdqn::experiments {

namespace fs = std::filesystem;

namespace {

// The keys RunSummary::to_json writes, in its order.
const std::vector<std::string>& summary_keys() {
  static const std::vector<std::string> keys{"env",  "model", "variant", "clip",
                                             "seed", "steps", "metrics", "wall_seconds"};
  return keys;
}

[[noreturn]] void bad(const std::string& source, const std::string& what) {
  throw std::invalid_argument(source + ": " + what);
}

const JsonValue& member(const JsonValue& doc, const std::string& key, const std::string& source) {
  const JsonValue* v = doc.find(key);
  if (v == nullptr) bad(source, "missing key '" + key + "'");
  return *v;
}

// RunSummary::to_json escapes only '"' and '\\', so a string with a control character would not
// come back as it was read.
const std::string& writable(const std::string& s, const std::string& key, const std::string& source) {
  for (const char c : s)
    if (static_cast<unsigned char>(c) < 0x20)
      bad(source, "key '" + key + "': a control character in the string cannot be written back unchanged");
  return s;
}

std::string text_of(const JsonValue& v, const std::string& key, const std::string& source) {
  if (!v.is_string()) bad(source, "key '" + key + "': expected a string, got " + type_name(v.type()));
  return writable(v.as_string(), key, source);
}

// A number, or NaN for null (the writer's form of a non-finite value).
double number_of(const JsonValue& v, const std::string& key, const std::string& source) {
  if (v.is_null()) return std::nan("");
  if (!v.is_number()) bad(source, "key '" + key + "': expected a number or null, got " + type_name(v.type()));
  return v.as_number();
}

int64_t integer_of(const JsonValue& v, const std::string& key, const std::string& source) {
  const double x = v.is_number() ? v.as_number() : std::nan("");
  if (!(std::floor(x) == x && std::fabs(x) <= 9007199254740992.0))  // 2^53: every such integer is a double
    bad(source, "key '" + key + "': expected an integer within +-2^53");
  return static_cast<int64_t>(x);
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::invalid_argument(path + ": cannot open");
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// The run directories below one PATH argument (see plan_rescore).
std::vector<std::string> run_dirs_of(const std::string& path) {
  const fs::path p(path);
  const std::string expected =
      " (expected a run directory: summary.json, metrics.csv, config.yaml; or a sweep: runs/*/)";
  if (!fs::exists(p)) bad(path, "no such file or directory" + expected);
  if (!fs::is_directory(p)) bad(path, "not a directory" + expected);
  if (fs::is_directory(p / "runs")) {
    std::vector<std::string> dirs;
    // core::list_directory rather than std::filesystem iteration: see core/file_tree.h.
    for (const std::string& name : core::list_directory((p / "runs").string()))
      if (fs::is_directory(p / "runs" / name)) dirs.push_back((p / "runs" / name).string());
    if (dirs.empty()) bad((p / "runs").string(), "a sweep's runs/ folder without any run directory");
    return dirs;
  }
  for (const char* f : {"summary.json", "metrics.csv", "config.yaml"})
    if (fs::exists(p / f)) return {path};
  bad(path, "neither a run directory nor a sweep directory" + expected);
}

RescoredRun rescore_run(const std::string& dir) {
  const fs::path d(dir);
  const std::string summary_path = (d / "summary.json").string(), csv = (d / "metrics.csv").string(),
                    config = (d / "config.yaml").string();
  for (const std::string& f : {csv, config})
    if (!fs::exists(f)) bad(f, "missing (rescore recomputes the scores from the run's metrics.csv and config.yaml)");
  const std::string old_text = slurp(summary_path);
  core::RunSummary summary = parse_run_summary(old_text, summary_path);
  const core::ExperimentConfig cfg = core::load_experiment(config);  // a broken one throws its ConfigError
  if (summary.steps != cfg.run.total_steps)
    bad(config, "run.total_steps is " + std::to_string(cfg.run.total_steps) + " but " + summary_path + " has steps " +
                    std::to_string(summary.steps) + " (is this the run's config?)");
  core::EpisodeReturns episodes;
  try {
    episodes = core::read_episode_returns(csv);
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
  if (!episodes.steps.empty() && episodes.steps.back() > cfg.run.total_steps)
    bad(csv, "an episode ends at step " + std::to_string(episodes.steps.back()) + ", after run.total_steps " +
                 std::to_string(cfg.run.total_steps) + " of " + config);

  RescoredRun r;
  r.dir = dir;
  r.scores = core::score_metrics(episodes.steps, episodes.returns, cfg.run.total_steps, cfg.run.smoothing);
  const bool had_keys = summary.metrics.count("late_smoothed_return") && summary.metrics.count("final_smoothed_return");
  core::set_score_metrics(summary.metrics, r.scores);
  r.new_text = summary.to_json();
  r.status = r.new_text == old_text ? "unchanged" : had_keys ? "updated" : "added";
  return r;
}

}  // namespace

core::RunSummary parse_run_summary(const std::string& text, const std::string& source) {
  JsonValue doc;
  try {
    doc = parse_json(text, source);
  } catch (const JsonError& e) {
    throw std::invalid_argument(e.what());
  }
  if (!doc.is_object())
    bad(source, std::string("expected a JSON object at the top level, got ") + type_name(doc.type()));
  const std::set<std::string> known(summary_keys().begin(), summary_keys().end());
  for (const auto& kv : doc.as_object())
    if (!known.count(kv.first))
      bad(source,
          "unknown key '" + kv.first + "' (rescore rewrites the file as the trainer writes it and would drop it)");
  core::RunSummary s;
  s.env = text_of(member(doc, "env", source), "env", source);
  s.model = text_of(member(doc, "model", source), "model", source);
  s.variant = text_of(member(doc, "variant", source), "variant", source);
  s.clip = number_of(member(doc, "clip", source), "clip", source);
  s.seed = integer_of(member(doc, "seed", source), "seed", source);
  s.steps = integer_of(member(doc, "steps", source), "steps", source);
  const JsonValue& metrics = member(doc, "metrics", source);
  if (!metrics.is_object())
    bad(source, std::string("key 'metrics': expected an object, got ") + type_name(metrics.type()));
  for (const auto& [name, value] : metrics.as_object()) {
    s.metrics[writable(name, "metrics." + name, source)] = number_of(value, "metrics." + name, source);
  }
  s.wall_seconds = number_of(member(doc, "wall_seconds", source), "wall_seconds", source);
  return s;
}

RescorePlan plan_rescore(const std::vector<std::string>& paths) {
  if (paths.empty()) throw std::invalid_argument("rescore: no PATH given");
  RescorePlan plan;
  std::set<std::string> seen;
  for (const std::string& path : paths) {
    for (const std::string& dir : run_dirs_of(path)) {
      if (!seen.insert(fs::weakly_canonical(dir).string()).second) continue;  // the same run named twice
      if (!fs::exists(fs::path(dir) / "summary.json")) {
        plan.incomplete.push_back(dir);
        continue;
      }
      plan.runs.push_back(rescore_run(dir));
    }
  }
  return plan;
}

void apply_rescore(const RescorePlan& plan) {
  for (const RescoredRun& r : plan.runs)
    if (r.status != "unchanged") core::write_file_atomic((fs::path(r.dir) / "summary.json").string(), r.new_text);
}

}  // namespace mdqn::experiments
