#pragma once
// The paper's result tables: per group, one row per (model, variant, clip)
// with Max, Min, Mean ± Std over seeds, a two-sample t-test and Cohen's d against the reference
// row, plus the IQM with a 95 % stratified-bootstrap CI.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "experiments/stats/bootstrap.h"
#include "experiments/stats/descriptive.h"
#include "experiments/stats/t_test.h"
#include "experiments/tables/reference.h"
#include "experiments/tables/run_record.h"

namespace mdqn::experiments {

/// How tables are built from the runs.
struct TableOptions {
  std::string metric = "mean_smoothed_return";    ///< key of summary.json "metrics"
  ReferenceSpec reference;                        ///< the row the tests compare against
  stats::TTestKind test = stats::TTestKind::kWelch;
  stats::BootstrapOptions bootstrap;              ///< IQM interval (rliable defaults)
  /// false: one table per env (ablation variants are rows, as in the paper's Tables 5-7);
  /// true: one table per (env, variant), each against the reference model:clip of that variant.
  bool per_variant = false;
  /// A line every output carries when runs are left out (`mdqn table --allow-incomplete`), e.g.
  /// "incomplete: 85 of 90 runs (2 failed, 3 missing)"; empty when the sweep is complete.
  std::string incomplete_note;
};

/// One row: the scores of all seeds of one (model, variant, clip) cell and their statistics.
struct TableRow {
  std::string model;
  std::string variant;
  double clip = 0;
  std::vector<int64_t> seeds;   ///< ascending
  std::vector<double> scores;   ///< metric per seed, same order as `seeds`
  stats::Describe describe;
  double iqm = 0;
  stats::Interval iqm_ci;
  bool is_reference = false;
  stats::TTestResult test;                 ///< row vs reference (undefined on the reference row)
  std::optional<double> cohens_d;          ///< row vs reference
};

/// One group (an env, or an env and variant) of rows.
struct ResultTable {
  std::string env;
  std::string variant;          ///< the group's variant when per_variant, else ""
  bool several_variants = false;///< rows differ in variant (writers then show a Variant column)
  int64_t min_steps = 0;        ///< fewest summary.json `steps` of the group's runs
  int64_t max_steps = 0;        ///< most; the titles state the budget (paper_budget.h)
  /// The paper's order: per variant (full, no_per, last_state, no_encoder) mamba, lstm, transformer,
  /// dqn, others, clip descending; fixed-policy baselines last.
  std::vector<TableRow> rows;
};

/// Groups `runs` and computes every row. Fixed-policy baselines without the metric (a TD loss) are
/// left out; any other run without it is an error. Throws std::runtime_error when the reference cell is
/// missing from a group (listing the cells there), when two runs share a cell and seed (naming both
/// files), or when a run lacks the metric (naming the file).
std::vector<ResultTable> build_tables(const std::vector<RunRecord>& runs, const TableOptions& options);

/// Paper-style display names: mamba -> "Mamba-DQN", no_per -> "No PER"; unknown names unchanged.
std::string display_model(const std::string& model);
std::string display_variant(const std::string& variant);
/// Fixed-policy baseline rows ("random", "constant:K"), which learn nothing, so their clip is moot.
bool is_baseline(const std::string& model);
/// "1.0", "0.5", "0.1"; 0 -> "none" (clipping off).
std::string display_clip(double clip);

}  // namespace mdqn::experiments
