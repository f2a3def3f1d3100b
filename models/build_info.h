#pragma once
// What the linked LibTorch is and which BLAS the process really loaded (for `mdqn version` and
// `mdqn bench blas`): Debian's libtorch uses whatever libblas.so.3 resolves to.
#include <string>

namespace mdqn::models {

struct TorchInfo {
  std::string torch_version;   ///< e.g. "1.13.1"
  bool cuda_available = false; ///< torch::cuda::is_available()
  int cuda_devices = 0;
  bool cuda_ops_built = false; ///< the CUDA selective-scan kernels were compiled in
  std::string blas;            ///< loaded BLAS shared object(s), from /proc/self/maps
  int intra_op_threads = 1;
};

/// Runs a tiny matmul first so the BLAS library is loaded, then inspects the process.
TorchInfo torch_info();

/// GFLOP/s of an n x n float32 matmul on CPU (median of `repeats`, after warm-up).
double matmul_gflops(int n, int repeats);

}  // namespace mdqn::models
