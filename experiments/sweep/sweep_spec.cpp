#include "experiments/sweep/sweep_spec.h"

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <sstream>

#include "config/config_reader.h"
#include "core/experiment_config.h"
#include "core/run_labels.h"
#include "envs/registry.h"
#include "models/encoders/encoder_kind.h"

namespace mdqn::experiments {

namespace fs = std::filesystem;

namespace {
// "a, b, c" for an issue message.
std::string joined(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

std::string clip_text(double c) {
  std::ostringstream os;
  os << c;
  return os.str();
}
}  // namespace

std::string sweep_dir(const SweepSpec& spec) { return (fs::path(spec.out_dir) / spec.name).string(); }

namespace {
// Names the run <env>__<model>__<variant>__clip<c>__seed<s> (file-name safe: ALE/Pong-v5 ->
// ALE_Pong-v5, constant:3 -> constant-3) and points its config at <sweep>/runs/<name>.
void place_run(const SweepSpec& spec, PlannedRun& run, const std::string& model, const std::string& variant,
               const std::string& clip, int64_t seed) {
  run.name = run.config.env.id + "__" + model + "__" + variant + "__clip" + clip + "__seed" + std::to_string(seed);
  for (char& ch : run.name)
    if (ch == '/' || ch == ':') ch = ch == '/' ? '_' : '-';
  const fs::path runs = fs::path(sweep_dir(spec)) / "runs";
  run.dir = (runs / run.name).string();
  run.config.run.name = run.name;
  run.config.run.out_dir = runs.string();
}
}  // namespace

SweepSpec load_sweep(const std::string& file, const std::vector<std::string>& extra_overrides) {
  SweepSpec s;
  s.file = file;
  config::ConfigReader root(config::load_config_layers(file));
  config::ConfigReader r = root.child("sweep");
  if (!root.has("sweep")) r.add_issue("sweep", "expected a `sweep:` mapping (name, base, models, clips, seeds...)");
  auto non_empty = [](const std::string& v) { return v.empty() ? std::string("a non-empty string") : std::string(); };
  r.read("name", s.name, [](const std::string& v) {
    return v.empty() || v.find('/') != std::string::npos ? std::string("a non-empty name without '/'") : std::string();
  });
  r.read("base", s.base, non_empty);
  r.read("out_dir", s.out_dir, non_empty);
  r.read("models", s.models);
  r.read("variants", s.variants);
  r.read("clips", s.clips);
  r.read("seeds", s.seeds);
  r.read("set", s.overrides);
  r.read("baselines", s.baselines);
  for (const auto& b : s.baselines)
    if (b != "random" && b != "constant") r.add_issue("baselines", "expected baselines from {random, constant}, got '" + b + "'");
  {
    config::ConfigReader ref = r.child("reference");
    ref.read("model", s.reference_model);
    ref.read("clip", s.reference_clip, config::non_negative());
    ref.read_choice("variant", s.reference_variant, core::variant_names());
    ref.finish();
  }
  const std::vector<std::string> kinds = models::encoder_names();
  for (const auto& m : s.models)
    if (std::find(kinds.begin(), kinds.end(), m) == kinds.end())
      r.add_issue("models", "expected models from the registered encoders {" + joined(kinds) + "}, got '" + m + "'");
  for (const auto& v : s.variants)
    if (!core::find_variant(v))
      r.add_issue("variants", "expected variants from {" + joined(core::variant_names()) + "}, got '" + v + "'");
  for (double c : s.clips)
    if (c < 0) r.add_issue("clips", "expected clips >= 0, got " + clip_text(c));
  for (int64_t seed : s.seeds)
    if (seed < 0) r.add_issue("seeds", "expected seeds >= 0, got " + std::to_string(seed));
  if (s.models.empty() || s.variants.empty() || s.clips.empty() || s.seeds.empty())
    r.add_issue("models", "expected non-empty models, variants, clips and seeds");
  if (s.name.empty()) r.add_issue("name", "expected a sweep name (missing)");
  if (s.base.empty()) r.add_issue("base", "expected the base experiment YAML (missing)");
  r.finish();
  root.finish();
  root.throw_if_issues();
  s.base = (fs::path(file).parent_path() / s.base).string();
  s.overrides.insert(s.overrides.end(), extra_overrides.begin(), extra_overrides.end());
  return s;
}

std::vector<PlannedRun> plan_sweep(const SweepSpec& spec) {
  const std::vector<config::ConfigLayer> base = config::load_config_layers(spec.base);
  std::vector<PlannedRun> runs;
  std::vector<config::ConfigIssue> issues;
  for (const auto& model : spec.models)
    for (const auto& variant : spec.variants)
      for (double clip : spec.clips)
        for (int64_t seed : spec.seeds) {
          PlannedRun run;
          run.overrides = spec.overrides;
          run.overrides.push_back("model.encoder=" + model);
          for (const auto& o : core::parse_variant(variant).overrides) run.overrides.push_back(o);
          run.overrides.push_back("run.variant=" + variant);
          run.overrides.push_back("agent.grad_clip=" + clip_text(clip));
          run.overrides.push_back("run.seed=" + std::to_string(seed));
          std::vector<config::ConfigLayer> layers = base;
          for (const auto& o : run.overrides) layers.push_back(config::parse_override(o));
          try {
            run.config = core::decode_experiment(layers);
          } catch (const config::ConfigError& e) {
            issues.insert(issues.end(), e.issues().begin(), e.issues().end());
            continue;
          }
          place_run(spec, run, model, variant, clip_text(clip), seed);
          runs.push_back(std::move(run));
        }
  // Baseline rows: the same env, seeds and step window, a fixed policy and no learning.
  std::vector<std::string> policies;
  for (const auto& b : spec.baselines) {
    if (b == "random") policies.push_back(core::BaselinePolicy{}.to_string());
    if (b == "constant" && !runs.empty()) {
      const int64_t n = envs::make(runs.front().config.env.id, runs.front().config.env.options)->num_actions();
      for (int64_t k = 0; k < n; ++k)
        policies.push_back(core::BaselinePolicy{core::BaselinePolicy::Kind::kConstant, k}.to_string());
    }
  }
  for (const auto& policy : policies)
    for (int64_t seed : spec.seeds) {
      PlannedRun run;
      run.overrides = spec.overrides;
      run.overrides.push_back("run.baseline_policy=" + policy);
      run.overrides.push_back("run.seed=" + std::to_string(seed));
      run.overrides.push_back("run.checkpoint_every=0");
      std::vector<config::ConfigLayer> layers = base;
      for (const auto& o : run.overrides) layers.push_back(config::parse_override(o));
      run.config = core::decode_experiment(layers);
      place_run(spec, run, policy, core::kFullVariant, "0", seed);
      runs.push_back(std::move(run));
    }
  if (!issues.empty()) throw config::ConfigError(issues);
  return runs;
}

std::string sweep_yaml(const SweepSpec& s) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "sweep" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << s.name;
  out << YAML::Key << "base" << YAML::Value << fs::absolute(s.base).lexically_normal().string();
  out << YAML::Key << "out_dir" << YAML::Value << s.out_dir;
  out << YAML::Key << "models" << YAML::Value << YAML::Flow << s.models;
  out << YAML::Key << "variants" << YAML::Value << YAML::Flow << s.variants;
  out << YAML::Key << "clips" << YAML::Value << YAML::Flow << s.clips;
  out << YAML::Key << "seeds" << YAML::Value << YAML::Flow << s.seeds;
  out << YAML::Key << "set" << YAML::Value << YAML::Flow << s.overrides;
  out << YAML::Key << "baselines" << YAML::Value << YAML::Flow << s.baselines;
  out << YAML::Key << "reference" << YAML::Value << YAML::BeginMap << YAML::Key << "model" << YAML::Value
      << s.reference_model << YAML::Key << "clip" << YAML::Value << s.reference_clip << YAML::Key << "variant"
      << YAML::Value << s.reference_variant << YAML::EndMap;
  out << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace mdqn::experiments
