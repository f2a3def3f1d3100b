#include "experiments/tables/result_table.h"

#include <algorithm>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <tuple>

#include "core/run_labels.h"
#include "models/encoders/encoder_kind.h"

namespace mdqn::experiments {

bool is_baseline(const std::string& model) { return core::as_baseline_policy(model).has_value(); }

namespace {

// The registry's order (the paper's, new kinds where kinds.def puts them); unknown names sort after
// these, alphabetically.
int model_rank(const std::string& m) {
  static const std::vector<std::string> order = models::encoder_names();
  const auto it = std::find(order.begin(), order.end(), m);
  return it == order.end() ? static_cast<int>(order.size()) : static_cast<int>(it - order.begin());
}

// The paper's ablation order; unknown variants sort after the known ones.
int variant_rank(const std::string& v) {
  const core::Variant* known = core::find_variant(v);
  return known ? known->table_order : static_cast<int>(core::variant_names().size());
}

// Learned rows first (variant, model, clip descending), then the fixed-policy baselines.
bool row_before(const TableRow& a, const TableRow& b) {
  return std::make_tuple(is_baseline(a.model), variant_rank(a.variant), a.variant, model_rank(a.model), a.model, -a.clip) <
         std::make_tuple(is_baseline(b.model), variant_rank(b.variant), b.variant, model_rank(b.model), b.model, -b.clip);
}

struct Cell {
  TableRow row;
  std::vector<std::string> paths;
};

std::string cell_name(const TableRow& r) {
  return r.model + ":" + display_clip(r.clip) + ":" + r.variant;
}

void finish_row(TableRow& row, const TableOptions& options) {
  // Sort by seed so the scores order, and with it the bootstrap draws, do not depend on file order.
  std::vector<std::size_t> idx(row.seeds.size());
  for (std::size_t i = 0; i < idx.size(); ++i) idx[i] = i;
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return row.seeds[a] < row.seeds[b]; });
  std::vector<int64_t> seeds;
  std::vector<double> scores;
  for (std::size_t i : idx) {
    seeds.push_back(row.seeds[i]);
    scores.push_back(row.scores[i]);
  }
  row.seeds = std::move(seeds);
  row.scores = std::move(scores);
  row.describe = stats::describe(row.scores);
  row.iqm = stats::iqm(row.scores);
  row.iqm_ci = stats::iqm_bootstrap_ci(row.scores, options.bootstrap);
}

}  // namespace

std::string display_model(const std::string& model) {
  for (const auto& kind : models::encoder_kinds())
    if (kind.name == model) return kind.display_name;
  if (const std::optional<core::BaselinePolicy> p = core::as_baseline_policy(model))
    return p->kind == core::BaselinePolicy::Kind::kRandom ? "Random policy" : "Constant action " + std::to_string(p->action);
  return model;
}

std::string display_variant(const std::string& variant) {
  const core::Variant* known = core::find_variant(variant);
  return known ? known->display_name : variant;
}

std::string display_clip(double clip) {
  if (clip == 0) return "none";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", clip);
  // Keep clips like 0.25 exact instead of rounding them to 0.2.
  double back = 0;
  std::sscanf(buf, "%lf", &back);
  if (!same_clip(back, clip)) std::snprintf(buf, sizeof buf, "%g", clip);
  return buf;
}

std::vector<ResultTable> build_tables(const std::vector<RunRecord>& runs, const TableOptions& options) {
  if (runs.empty()) throw std::runtime_error("build_tables: no runs given");
  // group key -> cell key -> cell; std::map keeps groups sorted by env (and variant).
  std::map<std::pair<std::string, std::string>, std::vector<Cell>> groups;
  std::map<std::pair<std::string, std::string>, std::pair<int64_t, int64_t>> steps;  // group -> min, max
  for (const RunRecord& run : runs) {
    // A fixed policy has no TD loss (it never learns): leave it out of that table instead of failing.
    if (is_baseline(run.model) && run.metrics.count(options.metric) == 0) continue;
    const double score = metric_of(run, options.metric);
    const std::pair<std::string, std::string> key{run.env, options.per_variant ? run.variant : std::string()};
    auto& cells = groups[key];
    const auto range = steps.try_emplace(key, run.steps, run.steps).first;
    range->second.first = std::min(range->second.first, run.steps);
    range->second.second = std::max(range->second.second, run.steps);
    auto it = std::find_if(cells.begin(), cells.end(), [&](const Cell& c) {
      return c.row.model == run.model && c.row.variant == run.variant && same_clip(c.row.clip, run.clip);
    });
    if (it == cells.end()) {
      Cell c;
      c.row.model = run.model;
      c.row.variant = run.variant;
      c.row.clip = run.clip;
      cells.push_back(std::move(c));
      it = cells.end() - 1;
    }
    for (std::size_t i = 0; i < it->row.seeds.size(); ++i) {
      if (it->row.seeds[i] == run.seed) {
        throw std::runtime_error("two runs of " + run.env + " " + cell_name(it->row) + " with seed " +
                                 std::to_string(run.seed) + ": " + it->paths[i] + " and " + run.path +
                                 " (remove one of them)");
      }
    }
    it->row.seeds.push_back(run.seed);
    it->row.scores.push_back(score);
    it->paths.push_back(run.path);
  }

  std::vector<ResultTable> tables;
  for (auto& [key, cells] : groups) {
    ResultTable t;
    t.env = key.first;
    t.variant = key.second;
    t.min_steps = steps.at(key).first;
    t.max_steps = steps.at(key).second;
    for (Cell& c : cells) {
      finish_row(c.row, options);
      t.rows.push_back(std::move(c.row));
    }
    std::sort(t.rows.begin(), t.rows.end(), row_before);
    const std::string ref_variant = options.per_variant ? t.variant : options.reference.variant;
    const auto ref = std::find_if(t.rows.begin(), t.rows.end(), [&](const TableRow& r) {
      return r.model == options.reference.model && r.variant == ref_variant && same_clip(r.clip, options.reference.clip);
    });
    if (ref == t.rows.end()) {
      std::string have;
      for (const TableRow& r : t.rows) have += (have.empty() ? "" : ", ") + cell_name(r);
      throw std::runtime_error("reference " + options.reference.model + ":" + display_clip(options.reference.clip) + ":" +
                               ref_variant + " not found among the runs of " + t.env +
                               (t.variant.empty() ? "" : " (" + t.variant + ")") + "; cells there: " + have);
    }
    ref->is_reference = true;
    const stats::SampleStats ref_stats = stats::sample_stats(ref->scores);
    for (TableRow& r : t.rows) {
      t.several_variants = t.several_variants || r.variant != t.rows.front().variant;
      if (r.is_reference) continue;
      const stats::SampleStats s = stats::sample_stats(r.scores);
      r.test = stats::t_test_from_stats(s, ref_stats, options.test);
      r.cohens_d = stats::cohens_d(s, ref_stats);
    }
    tables.push_back(std::move(t));
  }
  // Groups by env name, then variants in the ablation order (full, no_per, last_state, no_encoder).
  std::stable_sort(tables.begin(), tables.end(), [](const ResultTable& a, const ResultTable& b) {
    return std::make_tuple(a.env, variant_rank(a.variant), a.variant) < std::make_tuple(b.env, variant_rank(b.variant), b.variant);
  });
  return tables;
}

}  // namespace mdqn::experiments
