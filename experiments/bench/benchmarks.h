#pragma once
// The benchmark suite behind `mdqn bench <what>`: one entry per benchmark, run alone or by `all`.
#include <functional>
#include <string>
#include <vector>

#include "experiments/bench/bench_report.h"

namespace mdqn::experiments {

struct Benchmark {
  std::string name;         ///< subcommand name: blas, scan, replay, env, train
  std::string description;  ///< one line for --help
  std::function<std::vector<BenchReport>(const BenchOptions&)> run;
  std::string large;        ///< --help of its --large flag (the heavy shapes); "" when it has none
};

/// Every benchmark, in the order `mdqn bench all` runs them.
const std::vector<Benchmark>& benchmarks();

std::vector<BenchReport> bench_blas(const BenchOptions& o);
/// Fused CPU selective scan vs reference, Mamba vs LSTM encoder; experiments/bench/bench_scan.cpp.
std::vector<BenchReport> bench_scan(const BenchOptions& o);
/// Env steps/s (C++, random policy) vs the upstream Python env; experiments/bench/bench_env.cpp.
std::vector<BenchReport> bench_env(const BenchOptions& o);
/// Fused CUDA selective scan vs the composed-op reference on the GPU; experiments/bench/bench_scan_cuda.cpp.
std::vector<BenchReport> bench_scan_cuda(const BenchOptions& o);
/// Replay add+sample+update cycle time and resident bytes vs the two-copies scheme; experiments/bench/bench_replay.cpp.
std::vector<BenchReport> bench_replay(const BenchOptions& o);
/// DQN updates/s and env steps/s per encoder, vs the Python reference; experiments/bench/bench_train.cpp.
std::vector<BenchReport> bench_train(const BenchOptions& o);
/// DQN updates/s on the GPU, eager vs CUDA-graph update; experiments/bench/bench_train_cuda.cpp.
std::vector<BenchReport> bench_train_cuda(const BenchOptions& o);
/// Aggregate env steps/s of population training vs P separate processes; bench_population.cpp.
std::vector<BenchReport> bench_population(const BenchOptions& o);
/// One single run of the separate-processes side of bench_population (its `--child` mode): prints
/// "ready" once its replay is filled, waits for a line on stdin, then prints "result STEPS SECONDS".
int bench_population_child(const BenchOptions& o);

}  // namespace mdqn::experiments
