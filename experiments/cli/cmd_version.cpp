#include <iostream>

#include <box2d/b2_common.h>
#if __has_include(<opencv2/core/version.hpp>)
#include <opencv2/core/version.hpp>
#endif

#include "envs/registry.h"
#include "experiments/cli/commands.h"
#include "models/build_info.h"

namespace mdqn::experiments {

void add_version_command(CLI::App& app, int& exit_code) {
  auto* cmd = app.add_subcommand("version", "Print mdqn, LibTorch, CUDA, BLAS, Box2D, OpenCV and ALE versions");
  cmd->callback([&exit_code] {
    const models::TorchInfo t = models::torch_info();
    std::cout << "mdqn      " << MDQN_VERSION << "\n"
              << "LibTorch  " << t.torch_version << " (intra-op threads " << t.intra_op_threads << ")\n"
              << "CUDA      " << (t.cuda_available ? "available, " + std::to_string(t.cuda_devices) + " device(s)" : "not available")
              << "; CUDA selective-scan kernels " << (t.cuda_ops_built ? "built" : "not built") << "\n"
              << "BLAS      " << t.blas << "\n"
              << "Box2D     " << b2_version.major << "." << b2_version.minor << "." << b2_version.revision << "\n"
#ifdef CV_VERSION
              << "OpenCV    " << CV_VERSION << "\n"
#else
              << "OpenCV    not built (rendering and videos off)\n"
#endif
              << "ALE       " << envs::atari_backend() << "\n";
    exit_code = kExitOk;
  });
}

}  // namespace mdqn::experiments
