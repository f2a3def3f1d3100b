// The `mdqn` binary: a thin main; everything lives in mdqn::experiments.
#include "experiments/cli/commands.h"

int main(int argc, char** argv) { return mdqn::experiments::run_cli(argc, argv); }
