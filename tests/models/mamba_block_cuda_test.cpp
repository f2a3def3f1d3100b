// [cuda] tests of MambaBlock on a GPU: the same block, moved to CUDA, against itself on the CPU, for
// the full forward and for last_only (the encoders' path: z and C projected for the last step and
// broadcast over L with stride 0, so the CUDA scan reads stride-0 rows), forward and every gradient.
// Compiled only when MDQN_HAS_CUDA_OPS; each case returns with a WARN when no CUDA device is present.
#include "tests/support/catch_torch.h"

#include <string>
#include <vector>

#include "models/mamba_block.h"
#include "tests/models/tensor_checks.h"

namespace {

using mdqn::testing::mismatch;

struct Pass {
  torch::Tensor y;
  std::vector<torch::Tensor> grads;  // input first, then the block's parameters in order
};

Pass run_block(mdqn::models::MambaBlock& block, const torch::Tensor& x, const torch::Tensor& g, bool last_only) {
  const torch::Tensor xi = x.detach().clone().requires_grad_(true);
  const torch::Tensor y = block->forward(xi, last_only);
  (y.select(1, y.size(1) - 1) * g).sum().backward();
  Pass p{y.detach().cpu(), {xi.grad().cpu()}};
  for (auto& t : block->parameters()) {
    p.grads.push_back(t.grad().cpu());
    t.mutable_grad() = torch::Tensor();  // no CPU gradient left behind when the block moves to CUDA
  }
  return p;
}

}  // namespace

TEST_CASE("MambaBlock cuda: full and last_only forward and gradients match the CPU block",
          "[cuda][models][mamba_block]") {
  if (!torch::cuda::is_available()) {
    WARN("no CUDA device: [cuda] MambaBlock checks skipped");
    return;
  }
  // The RL shape of the encoders (T = 8) and the Pong one (T = 4, N = 32), plus a length that is
  // not a multiple of the kernels' vector width.
  struct Case {
    int64_t Bsz, L, d_model, N;
  };
  for (const Case c : {Case{64, 8, 64, 16}, Case{32, 4, 128, 32}, Case{5, 13, 32, 16}}) {
    for (bool last_only : {false, true}) {
      INFO("Bsz " << c.Bsz << " L " << c.L << " d_model " << c.d_model << " N " << c.N << " last_only " << last_only);
      torch::manual_seed(11);
      mdqn::models::MambaConfig cfg;
      cfg.d_state = c.N;
      mdqn::models::MambaBlock block(c.d_model, cfg);
      const torch::Tensor x = torch::randn({c.Bsz, c.L, c.d_model});
      const torch::Tensor g = torch::randn({c.Bsz, c.d_model});
      const Pass cpu = run_block(block, x, g, last_only);
      block->to(torch::kCUDA);
      const Pass gpu = run_block(block, x.to(torch::kCUDA), g.to(torch::kCUDA), last_only);
      block->to(torch::kCPU);
      CHECK(mismatch(gpu.y, cpu.y, 1e-4, 1e-4) == "");
      const auto names = block->named_parameters().keys();
      REQUIRE(gpu.grads.size() == cpu.grads.size());
      for (size_t i = 0; i < cpu.grads.size(); ++i) {
        INFO((i == 0 ? std::string("input") : names[i - 1]));
        CHECK(mismatch(gpu.grads[i], cpu.grads[i], 1e-3, 1e-3) == "");
      }
    }
  }
}
