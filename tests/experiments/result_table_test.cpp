#include "experiments/tables/result_table.h"

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "experiments/cli/commands.h"
#include "experiments/tables/table_writers.h"
#include "tests/support/temp_dir.h"

using namespace mdqn::experiments;
namespace fs = std::filesystem;

namespace {

// Writes <sweep>/runs/<name>/summary.json in the trainer's format (core/run_files.h).
void write_summary(const fs::path& sweep, const std::string& model, double clip, int seed, double score,
                   const std::string& variant = "full", const std::string& env = "highway-fast-v0") {
  std::ostringstream name;
  name << env << "__" << model << "__" << variant << "__clip" << clip << "__seed" << seed;
  const fs::path dir = sweep / "runs" / name.str();
  fs::create_directories(dir);
  std::ofstream(dir / "summary.json") << "{\"env\": \"" << env << "\", \"model\": \"" << model << "\", \"variant\": \""
                                      << variant << "\", \"clip\": " << clip << ", \"seed\": " << seed
                                      << ",\n \"steps\": 20000, \"metrics\": {\"mean_smoothed_return\": " << score
                                      << ", \"mean_smoothed_td_loss\": 0.02, \"final_eval_return\": null},\n"
                                      << " \"wall_seconds\": 812.0}\n";
}

// Five seeds of mamba at clips 0.5 and 1.0 (the t_test_test vectors A and B), and lstm with one seed.
fs::path fake_sweep(const mdqn::testing::TempDir& tmp) {
  const fs::path sweep = tmp.path() / "sweep";
  const std::vector<double> a = {20.1, 19.5, 20.8, 18.9, 20.3};
  const std::vector<double> b = {17.2, 18.0, 16.5, 18.4, 17.1};
  for (int s = 0; s < 5; ++s) {
    write_summary(sweep, "mamba", 0.5, s, a[s]);
    write_summary(sweep, "mamba", 1.0, s, b[s]);
  }
  write_summary(sweep, "lstm", 0.5, 0, 12.3);
  return sweep;
}

TableOptions options_for(const std::string& ref) {
  TableOptions o;
  o.reference = parse_reference(ref);
  o.bootstrap.replicates = 2000;
  return o;
}

}  // namespace

TEST_CASE("table: rows per cell with Welch t, p and d against the reference row", "[experiments][tables]") {
  mdqn::testing::TempDir tmp;
  const SweepRuns sweep = load_sweep_runs(fake_sweep(tmp).string(), false);
  REQUIRE(sweep.runs.size() == 11);
  const auto tables = build_tables(sweep.runs, options_for("mamba:0.5"));
  REQUIRE(tables.size() == 1);
  const ResultTable& t = tables[0];
  CHECK(t.env == "highway-fast-v0");
  REQUIRE(t.rows.size() == 3);
  // The paper's order: Mamba clip 1.0, 0.5, then LSTM.
  CHECK(t.rows[0].model == "mamba");
  CHECK(t.rows[0].clip == 1.0);
  CHECK(t.rows[1].is_reference);
  CHECK(t.rows[2].model == "lstm");
  // B against A: scipy ttest_ind(B, A, equal_var=False) = -5.2516920186065787, p = 0.00077417685979059799.
  CHECK(*t.rows[0].test.t == Approx(-5.2516920186065787).epsilon(1e-12));
  CHECK(*t.rows[0].test.p_value == Approx(0.00077417685979059799).epsilon(1e-9));
  CHECK(*t.rows[0].cohens_d == Approx(-3.3214616697048331).epsilon(1e-12));
  CHECK(t.rows[0].seeds == std::vector<int64_t>{0, 1, 2, 3, 4});
  CHECK(t.rows[1].iqm == Approx(59.9 / 3));
  CHECK(t.rows[1].iqm_ci.low <= t.rows[1].iqm);
  CHECK(t.rows[1].iqm_ci.high >= t.rows[1].iqm);
  CHECK_FALSE(t.rows[2].test.defined());
}

TEST_CASE("table: Markdown has the paper's columns, n/a for one seed, and no NaN anywhere", "[experiments][tables]") {
  mdqn::testing::TempDir tmp;
  const fs::path sweep = fake_sweep(tmp);
  const TableOptions o = options_for("mamba:0.5");
  const auto tables = build_tables(load_sweep_runs(sweep.string(), false).runs, o);
  const std::string md = to_markdown(tables, o);
  CHECK_THAT(md, Catch::Contains("| Model | Clipping | Max | Min | Mean ± Std | t-Stat | p-Value | Cohen's d | IQM [95% CI] | n |"));
  CHECK_THAT(md, Catch::Contains("| Mamba-DQN | 1.0 | 18.40 | 16.50 | 17.44 ± 0.76 | -5.252 | 7.74e-04 | -3.321 |"));
  CHECK_THAT(md, Catch::Contains("| Mamba-DQN | 0.5 | 20.80 | 18.90 | 19.92 ± 0.74 | (reference) |  |  | 19.97 ["));
  CHECK_THAT(md, Catch::Contains("| LSTM-DQN | 0.5 | 12.30 | 12.30 | 12.30 ± n/a | n/a | n/a | n/a | 12.30 [12.30, 12.30] | 1 |"));
  CHECK_THAT(md, Catch::Contains("Welch's two-sample t-test"));
  CHECK_THAT(md, !Catch::Contains("nan") && !Catch::Contains("NaN") && !Catch::Contains("Variant"));

  const WrittenTables w = write_tables((sweep / "tables").string(), tables, o);
  CHECK(w.markdown == (sweep / "tables" / "mean_smoothed_return.md").string());
  std::ifstream csv_in(w.csv);
  std::string header, first;
  std::getline(csv_in, header);
  std::getline(csv_in, first);
  CHECK(header.rfind("metric,env,group_variant,model,variant,clip,n,seeds,max,min,mean,std,test,t_stat,df,p_value,", 0) == 0);
  CHECK(first.rfind("mean_smoothed_return,highway-fast-v0,,mamba,full,1,5,0;1;2;3;4,18.4,16.5,17.4", 0) == 0);
  CHECK_THAT(first, Catch::Contains(",welch,-5.2516920186065") && Catch::Contains(",0.00077417685979"));
  std::ifstream tex_in(w.latex);
  const std::string tex((std::istreambuf_iterator<char>(tex_in)), std::istreambuf_iterator<char>());
  CHECK_THAT(tex, Catch::Contains("\\toprule") && Catch::Contains("Mamba-DQN & 1.0 & 18.40 & 16.50 & 17.44 $\\pm$ 0.76 & $-$5.252"));
  CHECK_FALSE(fs::exists(w.csv + ".tmp"));
}

TEST_CASE("table: ablation variants are rows of one env table, compared with the full model", "[experiments][tables]") {
  mdqn::testing::TempDir tmp;
  const fs::path sweep = tmp.path() / "ablation";
  for (int s = 0; s < 3; ++s) {
    write_summary(sweep, "mamba", 0.5, s, 20.0 + s, "full");
    write_summary(sweep, "mamba", 0.5, s, 10.0 + 2 * s, "no_per");
    write_summary(sweep, "random", 0.5, s, 3.0 + s, "full");
  }
  TableOptions o = options_for("mamba:0.5");
  const auto runs = load_sweep_runs(sweep.string(), false).runs;
  const auto tables = build_tables(runs, o);
  REQUIRE(tables.size() == 1);
  CHECK(tables[0].several_variants);
  CHECK(tables[0].rows[0].variant == "full");
  CHECK(tables[0].rows[0].is_reference);
  CHECK(*tables[0].rows[1].test.t < 0);
  CHECK_THAT(to_markdown(tables, o), Catch::Contains("| Mamba-DQN | No PER | 0.5 |") &&
                                         Catch::Contains("| Random policy | - | - | 5.00 | 3.00 | 4.00 ± 1.00 |"));
  // Fixed-policy baselines come after every learned row, whatever their variant.
  CHECK(tables[0].rows.back().model == "random");
  // The baselines' TD loss is null (they never learn): the TD-loss table leaves them out.
  for (int s = 0; s < 3; ++s) {
    std::ofstream(sweep / "runs" / ("highway-fast-v0__random__full__clip0.5__seed" + std::to_string(s)) / "summary.json")
        << R"({"env": "highway-fast-v0", "model": "random", "variant": "full", "clip": 0.5, "seed": )" << s
        << R"(, "steps": 20000, "metrics": {"mean_smoothed_return": 3, "mean_smoothed_td_loss": null}})";
  }
  TableOptions td = o;
  td.metric = "mean_smoothed_td_loss";
  const auto td_tables = build_tables(load_sweep_runs(sweep.string(), false).runs, td);
  CHECK(td_tables[0].rows.size() == 2);
  CHECK(td_tables[0].rows.back().model == "mamba");
  o.per_variant = true;
  const auto per = build_tables(runs, o);
  REQUIRE(per.size() == 2);
  CHECK(per[0].variant == "full");
  CHECK(per[1].variant == "no_per");
  CHECK(per[1].rows[0].is_reference);
}

TEST_CASE("table: the reference comes from sweep.yaml (under sweep:) or a flag", "[experiments][tables]") {
  mdqn::testing::TempDir tmp;
  tmp.write("a.yaml", "sweep:\n  name: t2\n  reference: {model: mamba, clip: 0.5}\n");
  tmp.write("b.yaml", "reference: lstm:1.0:no_per\n");
  tmp.write("c.yaml", "sweep:\n  reference: {model: mamba, clip: fast}\n");
  tmp.write("d.yaml", "sweep:\n  name: t2\n");
  const auto a = read_sweep_reference((tmp.path() / "a.yaml").string());
  REQUIRE(a);
  CHECK(a->to_string() == "mamba:0.5:full");
  CHECK(read_sweep_reference((tmp.path() / "b.yaml").string())->to_string() == "lstm:1:no_per");
  CHECK_THROWS_WITH(read_sweep_reference((tmp.path() / "c.yaml").string()),
                    Catch::Contains("c.yaml:2: reference: clip: expected a number >= 0, got 'fast'"));
  CHECK_FALSE(read_sweep_reference((tmp.path() / "d.yaml").string()));
  CHECK_FALSE(read_sweep_reference((tmp.path() / "none.yaml").string()));
  CHECK_THROWS_WITH(parse_reference("mamba"), Catch::Contains("expected MODEL:CLIP or MODEL:CLIP:VARIANT") &&
                                                  Catch::Contains("got 'mamba'"));
  CHECK_THROWS_WITH(parse_reference("mamba:-1"), Catch::Contains("CLIP must be a number >= 0"));
}

TEST_CASE("table: a missing reference cell lists the cells there", "[experiments][tables]") {
  mdqn::testing::TempDir tmp;
  const auto runs = load_sweep_runs(fake_sweep(tmp).string(), false).runs;
  CHECK_THROWS_WITH(build_tables(runs, options_for("mamba:0.1")),
                    Catch::Contains("reference mamba:0.1:full not found among the runs of highway-fast-v0") &&
                        Catch::Contains("cells there: mamba:1.0:full, mamba:0.5:full, lstm:0.5:full"));
}

TEST_CASE("table: broken, incomplete and duplicate runs fail naming the file", "[experiments][tables]") {
  mdqn::testing::TempDir tmp;
  const fs::path sweep = fake_sweep(tmp);
  const TableOptions o = options_for("mamba:0.5");

  SECTION("a run directory without summary.json") {
    fs::create_directories(sweep / "runs" / "unfinished");
    CHECK_THROWS_WITH(load_sweep_runs(sweep.string(), false),
                      Catch::Contains("1 of 12 runs not complete: 1 unfinished") &&
                          Catch::Contains("still running): unfinished.") && Catch::Contains("--allow-incomplete"));
    const SweepRuns s = load_sweep_runs(sweep.string(), true);
    CHECK(s.runs.size() == 11);
    CHECK(s.incomplete.size() == 1);
  }
  SECTION("truncated JSON") {
    const fs::path dir = sweep / "runs" / "broken";
    fs::create_directories(dir);
    std::ofstream(dir / "summary.json") << "{\"env\": \"highway-fast-v0\", \"model\": ";
    CHECK_THROWS_WITH(load_sweep_runs(sweep.string(), false),
                      Catch::Contains("broken/summary.json:1:") && Catch::Contains("expected a JSON value, got end of file"));
  }
  SECTION("a missing or mistyped key") {
    const fs::path dir = sweep / "runs" / "nokey";
    fs::create_directories(dir);
    std::ofstream(dir / "summary.json") << R"({"env": "e", "model": "m", "variant": "full", "clip": "0.5", "seed": 1})";
    CHECK_THROWS_WITH(load_sweep_runs(sweep.string(), false),
                      Catch::Contains("nokey/summary.json: key 'clip': expected a number, got string"));
  }
  SECTION("a null or absent metric") {
    const auto runs = load_sweep_runs(sweep.string(), false).runs;
    TableOptions eval = o;
    eval.metric = "final_eval_return";
    CHECK_THROWS_WITH(build_tables(runs, eval), Catch::Contains("summary.json: metric 'final_eval_return' is null"));
    eval.metric = "mean_return";
    CHECK_THROWS_WITH(build_tables(runs, eval), Catch::Contains("metric 'mean_return' not found; it has: "
                                                                "mean_smoothed_return, mean_smoothed_td_loss"));
  }
  SECTION("two runs of one cell with the same seed") {
    const fs::path dir = sweep / "runs" / "zz_copy";
    fs::create_directories(dir);
    fs::copy_file(sweep / "runs" / "highway-fast-v0__lstm__full__clip0.5__seed0" / "summary.json", dir / "summary.json");
    CHECK_THROWS_WITH(build_tables(load_sweep_runs(sweep.string(), false).runs, o),
                      Catch::Contains("two runs of highway-fast-v0 lstm:0.5:full with seed 0") &&
                          Catch::Contains("zz_copy/summary.json"));
  }
  SECTION("no runs/ folder") {
    CHECK_THROWS_WITH(load_sweep_runs(tmp.path().string(), false), Catch::Contains("expected a runs/ folder"));
  }
}

TEST_CASE("table writers: number formats", "[experiments][tables]") {
  CHECK(format_p_value(0.0275) == "0.0275");
  CHECK(format_p_value(0.00455) == "0.00455");
  CHECK(format_p_value(0.00039) == "3.90e-04");
  CHECK(format_fixed(-0.0001, 2) == "0.00");
  CHECK(decimals_for(20.99) == 2);
  CHECK(decimals_for(0.0207) == 4);
  CHECK(decimals_for(236.56) == 2);
  CHECK(display_clip(0.25) == "0.25");
  CHECK(display_clip(0) == "none");
  CHECK(display_model("constant:1") == "Constant action 1");
}

TEST_CASE("mdqn table: writes the three files from sweep.yaml's reference, and bad input exits 2", "[experiments][tables][cli]") {
  mdqn::testing::TempDir tmp;
  const fs::path sweep = fake_sweep(tmp);
  const std::string dir = sweep.string();
  auto run = [](std::vector<std::string> args) {
    args.insert(args.begin(), "mdqn");
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    return run_cli(static_cast<int>(argv.size()), argv.data());
  };
  CHECK(run({"table", dir, "--quiet"}) == kExitBadInput);  // no sweep.yaml yet: no reference
  std::ofstream(sweep / "sweep.yaml") << "sweep:\n  name: fake\n  reference: {model: mamba, clip: 0.5, variant: full}\n";
  CHECK(run({"table", dir, "--quiet", "--bootstrap-replicates", "500"}) == kExitOk);
  CHECK(fs::exists(sweep / "tables" / "mean_smoothed_return.md"));
  CHECK(fs::exists(sweep / "tables" / "mean_smoothed_return.csv"));
  CHECK(fs::exists(sweep / "tables" / "mean_smoothed_return.tex"));
  CHECK(run({"table", dir, "--quiet", "--test", "student", "--metric", "mean_smoothed_td_loss", "--out",
             (tmp.path() / "out").string()}) == kExitOk);
  std::ifstream csv(tmp.path() / "out" / "mean_smoothed_td_loss.csv");
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  CHECK_THAT(row, Catch::Contains(",student,"));
  CHECK(run({"table", dir, "--reference", "mamba"}) == kExitBadInput);
  CHECK(run({"table", dir, "--test", "bayes"}) == kExitBadInput);
  CHECK(run({"table", (tmp.path() / "nope").string()}) == kExitBadInput);
}
