#include "models/build_info.h"

#include <algorithm>
#include <chrono>
#include <fstream>
#include <set>
#include <vector>

#include <torch/torch.h>

namespace mdqn::models {

namespace {
std::string loaded_blas() {
  std::ifstream maps("/proc/self/maps");
  std::set<std::string> libs;
  for (std::string line; std::getline(maps, line);) {
    const auto slash = line.find('/');
    if (slash == std::string::npos) continue;
    const std::string path = line.substr(slash);
    const std::string base = path.substr(path.rfind('/') + 1);
    if (base.find("blas") != std::string::npos || base.find("mkl") != std::string::npos)
      libs.insert(path);
  }
  std::string out;
  for (const auto& l : libs) out += (out.empty() ? "" : ", ") + l;
  return out.empty() ? "none found (torch's internal BLAS, if any)" : out;
}
}  // namespace

TorchInfo torch_info() {
  TorchInfo info;
  auto a = torch::ones({8, 8});
  (void)torch::mm(a, a);
  info.torch_version = std::to_string(TORCH_VERSION_MAJOR) + "." + std::to_string(TORCH_VERSION_MINOR) + "." +
                       std::to_string(TORCH_VERSION_PATCH);
  info.cuda_available = torch::cuda::is_available();
  info.cuda_devices = info.cuda_available ? static_cast<int>(torch::cuda::device_count()) : 0;
#ifdef MDQN_HAS_CUDA_OPS
  info.cuda_ops_built = true;
#endif
  info.blas = loaded_blas();
  info.intra_op_threads = at::get_num_threads();
  return info;
}

double matmul_gflops(int n, int repeats) {
  torch::NoGradGuard no_grad;
  auto a = torch::randn({n, n});
  auto b = torch::randn({n, n});
  for (int i = 0; i < 2; ++i) (void)torch::mm(a, b);
  std::vector<double> secs;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    auto c = torch::mm(a, b);
    (void)c.data_ptr<float>();
    secs.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(secs.begin(), secs.end());
  const double med = secs[secs.size() / 2];
  return 2.0 * n * n * static_cast<double>(n) / med / 1e9;
}

}  // namespace mdqn::models
