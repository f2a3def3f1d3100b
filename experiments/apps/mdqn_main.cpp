// The `mdqn` binary: a thin main; the commands live in mdqn::experiments, the benchmarks behind
// `mdqn bench` in mdqn_bench (experiments/bench/).
#include "experiments/bench/bench_command.h"
#include "experiments/cli/commands.h"

int main(int argc, char** argv) {
  return mdqn::experiments::run_cli(argc, argv, {mdqn::experiments::add_bench_command});
}
