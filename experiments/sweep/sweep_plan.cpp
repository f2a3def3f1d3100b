#include "experiments/sweep/sweep_plan.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/experiment_config.h"
#include "core/run_files.h"
#include "experiments/sweep/populations.h"
#include "experiments/tables/json_value.h"
#include "util/json_text.h"

namespace mdqn::experiments {

using util::json_number;
using util::json_string;

namespace fs = std::filesystem;

namespace {
constexpr const char* kFormat = "mdqn-sweep-plan";

std::string absolute(const std::string& path) { return fs::absolute(path).lexically_normal().string(); }

// A number as an error message quotes it (infinities included, which JSON would write as null).
std::string number_text(double v) {
  std::ostringstream os;
  os << std::setprecision(17) << v;
  return os.str();
}

// Field access with errors that say where: "<source>: runs[3].dir: expected ..., got ...".
class Fields {
 public:
  Fields(const JsonValue& obj, std::string source, std::string where)
      : obj_(obj), source_(std::move(source)), where_(std::move(where)) {
    if (!obj.is_object()) fail("", std::string("expected an object, got ") + type_name(obj.type()));
  }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    const std::string path = where_.empty() ? key : (key.empty() ? where_ : where_ + "." + key);
    throw std::invalid_argument(source_ + ": " + (path.empty() ? "" : path + ": ") + what);
  }
  const JsonValue& get(const std::string& key, JsonValue::Type type) {
    seen_.insert(key);
    const JsonValue* v = obj_.find(key);
    if (v == nullptr) fail(key, std::string("expected a ") + type_name(type) + " (missing)");
    if (v->type() != type) fail(key, std::string("expected a ") + type_name(type) + ", got " + type_name(v->type()));
    return *v;
  }
  std::string text(const std::string& key, bool non_empty = true) {
    const std::string& s = get(key, JsonValue::Type::kString).as_string();
    if (non_empty && s.empty()) fail(key, "expected a non-empty string");
    return s;
  }
  std::string abs_path(const std::string& key) {
    const std::string s = text(key);
    if (!fs::path(s).is_absolute()) fail(key, "expected an absolute path, got '" + s + "'");
    return s;
  }
  // An optional key: nullptr when absent.
  const JsonValue* optional(const std::string& key, JsonValue::Type type) {
    seen_.insert(key);
    const JsonValue* v = obj_.find(key);
    if (v != nullptr && v->type() != type)
      fail(key, std::string("expected a ") + type_name(type) + ", got " + type_name(v->type()));
    return v;
  }
  double non_negative(const std::string& key) {
    const double x = get(key, JsonValue::Type::kNumber).as_number();
    if (x < 0) fail(key, "expected a number >= 0, got " + number_text(x));
    return x;
  }
  // Unknown keys are refused, as in configs: a typo must not be silently ignored.
  void finish() const {
    for (const auto& kv : obj_.as_object())
      if (!seen_.count(kv.first)) fail(kv.first, "unknown key");
  }

 private:
  const JsonValue& obj_;
  std::string source_, where_;
  std::set<std::string> seen_;
};
// "populations": lists of run names; every run in exactly one.
std::vector<std::vector<size_t>> populations_from_json(const JsonValue& groups, const std::vector<PlanRun>& runs,
                                                       const std::string& source) {
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < runs.size(); ++i) index[runs[i].name] = i;
  std::vector<int> seen(runs.size(), 0);
  std::vector<std::vector<size_t>> out;
  auto fail = [&](const std::string& where, const std::string& what) {
    throw std::invalid_argument(source + ": " + where + ": " + what);
  };
  for (size_t g = 0; g < groups.as_array().size(); ++g) {
    const JsonValue& group = groups.as_array()[g];
    const std::string where = "populations[" + std::to_string(g) + "]";
    if (!group.is_array() || group.as_array().empty()) fail(where, "expected a non-empty array of run names");
    out.emplace_back();
    for (size_t k = 0; k < group.as_array().size(); ++k) {
      const JsonValue& name = group.as_array()[k];
      const std::string at = where + "[" + std::to_string(k) + "]";
      if (name.type() != JsonValue::Type::kString) fail(at, "expected a run name");
      const auto it = index.find(name.as_string());
      if (it == index.end()) fail(at, "no run named '" + name.as_string() + "'");
      if (seen[it->second]++) fail(at, "run '" + name.as_string() + "' is in a second population");
      out.back().push_back(it->second);
    }
  }
  for (size_t i = 0; i < runs.size(); ++i)
    if (!seen[i]) fail("populations", "run '" + runs[i].name + "' is in no population");
  return out;
}

// "expected_runs": unique names, every run among them.
std::vector<std::string> expected_from_json(const JsonValue& names, const std::vector<PlanRun>& runs,
                                            const std::string& source) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (size_t k = 0; k < names.as_array().size(); ++k) {
    const JsonValue& name = names.as_array()[k];
    const std::string at = source + ": expected_runs[" + std::to_string(k) + "]: ";
    if (name.type() != JsonValue::Type::kString || name.as_string().empty())
      throw std::invalid_argument(at + "expected a run name");
    if (!seen.insert(name.as_string()).second) throw std::invalid_argument(at + "'" + name.as_string() + "' twice");
    out.push_back(name.as_string());
  }
  for (const PlanRun& r : runs)
    if (!seen.count(r.name)) throw std::invalid_argument(source + ": expected_runs: run '" + r.name + "' is not in it");
  return out;
}
}  // namespace

SweepPlan make_plan(const SweepSpec& spec, const std::vector<PlannedRun>& runs, int64_t max_population) {
  SweepPlan plan;
  plan.sweep = spec.name;
  plan.sweep_dir = absolute(sweep_dir(spec));
  plan.sweep_yaml = sweep_yaml(spec);
  for (const auto& r : runs) {
    PlanRun p;
    p.name = r.name;
    p.dir = absolute(r.dir);
    p.config_yaml = core::to_yaml(r.config);
    p.num_cpus = static_cast<double>(r.config.run.threads);
    p.num_gpus = r.config.run.device.rfind("cuda", 0) == 0 ? 1.0 : 0.0;
    plan.expected_runs.push_back(p.name);
    plan.runs.push_back(std::move(p));
  }
  std::vector<size_t> all(plan.runs.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  plan.populations = group_populations(plan, all, max_population);
  return plan;
}

std::string plan_to_json(const SweepPlan& plan) {
  std::ostringstream os;
  os << "{\n  \"format\": " << json_string(kFormat) << ",\n  \"version\": " << kPlanVersion
     << ",\n  \"sweep\": " << json_string(plan.sweep) << ",\n  \"sweep_dir\": " << json_string(plan.sweep_dir)
     << ",\n  \"sweep_yaml\": " << json_string(plan.sweep_yaml) << ",\n  \"runs\": [";
  for (size_t i = 0; i < plan.runs.size(); ++i) {
    const PlanRun& r = plan.runs[i];
    os << (i ? "," : "") << "\n    {\"name\": " << json_string(r.name) << ",\n     \"dir\": " << json_string(r.dir)
       << ",\n     \"resources\": {\"num_cpus\": " << json_number(r.num_cpus)
       << ", \"num_gpus\": " << json_number(r.num_gpus)
       << "},\n     \"config_yaml\": " << json_string(r.config_yaml) << "}";
  }
  os << "\n  ],\n  \"expected_runs\": [";
  for (size_t i = 0; i < plan.expected_runs.size(); ++i)
    os << (i ? ",\n    " : "\n    ") << json_string(plan.expected_runs[i]);
  os << "\n  ],\n  \"populations\": [";
  for (size_t g = 0; g < plan.populations.size(); ++g) {
    os << (g ? ",\n    [" : "\n    [");
    for (size_t k = 0; k < plan.populations[g].size(); ++k)
      os << (k ? ", " : "") << json_string(plan.runs[plan.populations[g][k]].name);
    os << "]";
  }
  os << "\n  ]\n}\n";
  return os.str();
}

SweepPlan plan_from_json(const std::string& text, const std::string& source) {
  JsonValue doc;
  try {
    doc = parse_json(text, source);
  } catch (const JsonError& e) {
    throw std::invalid_argument(std::string("invalid plan: ") + e.what());
  }
  Fields top(doc, source, "");
  if (top.text("format") != kFormat) top.fail("format", std::string("expected \"") + kFormat + "\"");
  const double version = top.get("version", JsonValue::Type::kNumber).as_number();
  if (version != kPlanVersion && version != 1)
    top.fail("version", "expected 1 or " + std::to_string(kPlanVersion) + " (this mdqn's plan formats), got " +
                            number_text(version));
  SweepPlan plan;
  plan.sweep = top.text("sweep");
  plan.sweep_dir = top.abs_path("sweep_dir");
  plan.sweep_yaml = top.text("sweep_yaml");
  const auto& runs = top.get("runs", JsonValue::Type::kArray).as_array();
  if (runs.empty()) top.fail("runs", "expected at least one run");
  const JsonValue* populations = version >= 2 ? &top.get("populations", JsonValue::Type::kArray) : nullptr;
  const JsonValue* expected = top.optional("expected_runs", JsonValue::Type::kArray);
  top.finish();
  std::set<std::string> names, dirs;
  for (size_t i = 0; i < runs.size(); ++i) {
    Fields f(runs[i], source, "runs[" + std::to_string(i) + "]");
    PlanRun r;
    r.name = f.text("name");
    if (r.name.find('/') != std::string::npos) f.fail("name", "expected a name without '/', got '" + r.name + "'");
    r.dir = f.abs_path("dir");
    r.config_yaml = f.text("config_yaml");
    Fields res(f.get("resources", JsonValue::Type::kObject), source, "runs[" + std::to_string(i) + "].resources");
    r.num_cpus = res.non_negative("num_cpus");
    r.num_gpus = res.non_negative("num_gpus");
    res.finish();
    f.finish();
    // A duplicated name or folder would run (and write) the same run twice.
    if (!names.insert(r.name).second) f.fail("name", "expected unique run names, got a second '" + r.name + "'");
    if (!dirs.insert(r.dir).second) f.fail("dir", "expected unique run folders, got a second '" + r.dir + "'");
    plan.runs.push_back(std::move(r));
  }
  if (populations) {
    plan.populations = populations_from_json(*populations, plan.runs, source);
  } else {
    for (size_t i = 0; i < plan.runs.size(); ++i) plan.populations.push_back({i});
  }
  if (expected) {
    plan.expected_runs = expected_from_json(*expected, plan.runs, source);
  } else {
    for (const PlanRun& r : plan.runs) plan.expected_runs.push_back(r.name);
  }
  return plan;
}

void write_plan(const std::string& path, const SweepPlan& plan) {
  const fs::path p(path);
  if (p.has_parent_path()) fs::create_directories(p.parent_path());
  core::write_file_atomic(path, plan_to_json(plan));
}

SweepPlan read_plan(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw std::invalid_argument("cannot read plan " + path + " (missing or not a file)");
  std::ifstream f(path, std::ios::binary);
  std::ostringstream text;
  text << f.rdbuf();
  if (!f) throw std::invalid_argument("cannot read plan " + path);
  return plan_from_json(text.str(), path);
}

}  // namespace mdqn::experiments
