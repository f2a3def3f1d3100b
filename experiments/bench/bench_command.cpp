// `mdqn bench <what>`: one subcommand per benchmark (benchmarks.cpp) plus `all`, with the common
// flags; each prints its report and, with --json, writes it.
#include "experiments/bench/bench_command.h"

#include <iostream>

#include "experiments/bench/benchmarks.h"
#include "experiments/cli/commands.h"
#include "models/encoders/encoder_kind.h"

namespace mdqn::experiments {

void add_bench_command(CLI::App& app, int& exit_code) {
  auto* bench = app.add_subcommand(
      "bench", "Benchmarks that measure side-by-side ratios in one run (medians); each finishes in about two "
               "minutes or less on a 2-core machine with its defaults");
  bench->require_subcommand(1);
  static BenchOptions options;
  static std::string json;
  static bool full = false;  // `all --full`
  auto add_common = [](CLI::App* c) {
    c->add_option("--json", json, "also write the figures as JSON to this file");
    c->add_option("--repeats", options.repeats, "measured repeats per row (after warm-up; default: each benchmark's own)")
        ->check(CLI::Range(1, 100000));
    c->add_flag("--quick", options.quick, "smaller and fewer repeats (smoke test)");
    c->add_option("--env", options.env, "env id for env/train benchmarks (default: each benchmark's set)");
    c->add_option("--model", options.model, "encoder kind for the train and train-cuda benchmarks (`mdqn config encoders`)")
        ->check(CLI::IsMember(models::encoder_names()));
    c->add_flag("--vs-python", options.vs_python, "also run the Python reference in this invocation and print ratios");
    c->add_option("--device", options.device, "device for the scan and population benchmarks")
        ->check(CLI::IsMember({"cpu", "cuda"}));
  };
  auto add_population = [](CLI::App* c) {
    c->add_option("--members", options.members, "population sizes P, e.g. --members 1,5,15,60 (default: 1,5 on "
                                                "the CPU, 1,5,15 with --large; 1,5,15,60 on CUDA)")
        ->delimiter(',')
        ->check(CLI::Range(int64_t{1}, int64_t{4096}));
    c->add_flag("--graph", options.graph, "CUDA graphs for the updates and the acting forward (--device cuda)");
    c->add_option("--steps", options.steps, "timed env steps after learning starts (default: 30 CPU, 60 with --large; 300 CUDA)")
        ->check(CLI::Range(int64_t{1}, int64_t{10000000}));
    c->add_option("--threads", options.threads,
                  "intra-op threads of the population process (run.threads; default: 1 on the CPU, every core on "
                  "CUDA; its envs, "
                  "sampling and priorities run on a pool of one thread per core, at most P); the separate "
                  "processes get one each")
        ->check(CLI::Range(1, 1024));
    c->add_option("--separate-max", options.separate_max,
                  "largest P also run as P separate processes (each holds a LibTorch, ~0.3 GB of memory)")
        ->check(CLI::Range(int64_t{0}, int64_t{4096}));
  };
  static bool population_child = false;  // --child of `bench population`: one separate-process run
  for (const Benchmark& b : benchmarks()) {
    auto* c = bench->add_subcommand(b.name, b.description);
    add_common(c);
    if (!b.large.empty()) c->add_flag("--large", options.large, b.large);
    const bool population = b.name == "population";
    if (b.name == "env")
      c->add_option("--members", options.members,
                    "envs P of the lockstep rows, e.g. --members 4,16 (default: one per core, at most 4)")
          ->delimiter(',')
          ->check(CLI::Range(int64_t{2}, int64_t{1024}));
    if (population) {
      add_population(c);
      c->add_flag("--child", population_child, "one run of the separate-processes side (used by the benchmark itself)")
          ->group("");  // hidden
      c->add_option("--seed", options.seed, "seed of a --child run")->group("");
      c->preparse_callback([](size_t) { population_child = false; });
    }
    c->callback([&exit_code, &b, population] {
      if (population) {
        if (options.graph && options.device != "cuda")
          throw std::invalid_argument("bench population: --graph needs --device cuda");
        if (population_child) {
          exit_code = bench_population_child(options);
          return;
        }
      }
      const auto reports = b.run(options);
      for (const auto& r : reports) print_report(r);
      if (!json.empty()) write_json(reports, json);
      exit_code = kExitOk;
    });
  }
  auto* all = bench->add_subcommand("all", "run every benchmark (blas, scan, env, scan-cuda, replay, train, train-cuda, "
                                           "population as built), each in its --quick form unless --full");
  add_common(all);
  all->add_flag("--full", full, "each benchmark with its own defaults instead of --quick (several minutes)");
  all->add_flag("--large", options.large, "with --full: also each benchmark's heavy shapes (see its --help)");
  all->callback([&exit_code] {
    if (options.large && !full) throw std::invalid_argument("bench all: --large needs --full");
    BenchOptions o = options;
    if (!full) o.quick = true;
    std::vector<BenchReport> reports;
    for (const Benchmark& b : benchmarks()) {
      for (auto& r : b.run(o)) {
        print_report(r);
        reports.push_back(std::move(r));
      }
    }
    if (!json.empty()) write_json(reports, json);
    exit_code = kExitOk;
  });
}

}  // namespace mdqn::experiments
