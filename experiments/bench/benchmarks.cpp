// The list behind `mdqn bench <what>` and `mdqn bench all`: one line per benchmark.
#include "experiments/bench/benchmarks.h"

namespace mdqn::experiments {

const std::vector<Benchmark>& benchmarks() {
  static const std::vector<Benchmark> all = {
      {"blas", "which BLAS is loaded and matmul GFLOP/s", bench_blas, ""},
      {"scan", "fused CPU selective scan vs the composed-op reference; Mamba vs LSTM encoder", bench_scan,
       "also the (16,1024,1024,16) shape: its composed reference takes about 12 GB and over 10 minutes on 2 cores"},
      {"env", "env steps/s with a random policy, and the ratio to the upstream Python env", bench_env, ""},
      {"scan-cuda", "fused CUDA selective scan vs the composed-op reference on the GPU (skips without one)",
       bench_scan_cuda, ""},
      {"replay", "replay add+sample(64)+update cycle time and resident bytes vs the two-copies scheme", bench_replay, ""},
      {"train", "DQN updates/s and env steps/s per encoder (--vs-python: ratio to the PyTorch reference)", bench_train,
       ""},
      {"train-cuda", "DQN updates/s on the GPU per encoder, eager vs CUDA-graph update (skips without one)",
       bench_train_cuda, ""},
      {"population",
       "aggregate env steps/s of population training (one update per step) per encoder and P, vs P separate "
       "processes at the same time (--device, --graph, --members, --steps, --threads)",
       bench_population,
       "on the CPU: P = 1, 5, 15, 60 timed steps and 3 rounds (the default: P = 1, 5, 30 steps, one round; "
       "--members, --steps and --repeats override each); about 15 minutes on 2 cores"},
  };
  return all;
}

}  // namespace mdqn::experiments
