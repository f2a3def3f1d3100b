#include <iostream>

#include "experiments/bench/benchmarks.h"
#include "experiments/cli/commands.h"
#include "models/model_config.h"

namespace mdqn::experiments {

void add_bench_command(CLI::App& app, int& exit_code) {
  auto* bench = app.add_subcommand("bench", "Benchmarks that measure side-by-side ratios in one run (medians)");
  bench->require_subcommand(1);
  static BenchOptions options;
  static std::string json;
  auto add_common = [](CLI::App* c) {
    c->add_option("--json", json, "also write the figures as JSON to this file");
    c->add_option("--repeats", options.repeats, "measured repeats per row (after warm-up)")->check(CLI::Range(1, 100000));
    c->add_flag("--quick", options.quick, "smaller and fewer repeats (smoke test)");
    c->add_option("--env", options.env, "env id for env/train benchmarks (default: each benchmark's set)");
    c->add_option("--model", options.model, "encoder kind for the train and train-cuda benchmarks: dqn, lstm, transformer, mamba")
        ->check(CLI::IsMember(models::kEncoderKinds));
    c->add_flag("--vs-python", options.vs_python, "also run the Python reference in this invocation and print ratios");
    c->add_option("--device", options.device, "device for the scan benchmark")->check(CLI::IsMember({"cpu", "cuda"}));
  };
  for (const Benchmark& b : benchmarks()) {
    auto* c = bench->add_subcommand(b.name, b.description);
    add_common(c);
    c->callback([&exit_code, &b] {
      const auto reports = b.run(options);
      for (const auto& r : reports) print_report(r);
      if (!json.empty()) write_json(reports, json);
      exit_code = kExitOk;
    });
  }
  auto* all = bench->add_subcommand("all", "run every benchmark (blas, scan, replay, env, train as built)");
  add_common(all);
  all->callback([&exit_code] {
    std::vector<BenchReport> reports;
    for (const Benchmark& b : benchmarks()) {
      for (auto& r : b.run(options)) {
        print_report(r);
        reports.push_back(std::move(r));
      }
    }
    if (!json.empty()) write_json(reports, json);
    exit_code = kExitOk;
  });
}

}  // namespace mdqn::experiments
