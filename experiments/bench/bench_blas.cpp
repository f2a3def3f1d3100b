// `mdqn bench blas`: which BLAS LibTorch loaded, and how fast a float32 matmul runs with it.
#include "experiments/bench/benchmarks.h"
#include "models/build_info.h"

namespace mdqn::experiments {

std::vector<BenchReport> bench_blas(const BenchOptions& o) {
  BenchReport r;
  r.title = "BLAS (float32 matmul through LibTorch)";
  const models::TorchInfo info = models::torch_info();
  r.notes.push_back("BLAS loaded: " + info.blas);
  r.notes.push_back("intra-op threads: " + std::to_string(info.intra_op_threads));
  for (int n : {128, 512}) {
    const int reps = o.quick ? 3 : std::max(3, repeats_or(o, 20) / 2);
    const double g = models::matmul_gflops(n, reps);
    r.rows.push_back({std::to_string(n) + "x" + std::to_string(n) + " matmul", g, g, g, "GFLOP/s", reps});
  }
  return {r};
}

}  // namespace mdqn::experiments
