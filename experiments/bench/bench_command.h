#pragma once
// `mdqn bench <what>`: the subcommand over the benchmark suite (benchmarks.h), registered on the
// mdqn binary's app by its main (experiments/apps/mdqn_main.cpp) through run_cli's extra commands.
#include <CLI/CLI.hpp>

namespace mdqn::experiments {

/// Registers `bench` and one subcommand per benchmark (plus `all`) with their --help text; the
/// callback runs them and sets the exit code.
void add_bench_command(CLI::App& app, int& exit_code);

}  // namespace mdqn::experiments
