// `mdqn bench scan`: the fused CPU selective scan against the composed-op reference (forward +
// backward, same process, same allocator setting), and the Mamba encoder against the LSTM encoder
// at the paper's highway shape.
#include <torch/torch.h>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <string>
#include <vector>

#include "experiments/bench/benchmarks.h"
#include "models/encoder.h"
#include "models/ops/selective_scan.h"
#include "models/ops/selective_scan/selective_scan_ref.h"

namespace mdqn::experiments {
namespace {

// glibc returns freed autograd temporaries to the kernel and faults them back in on every update
// (performance-notes.md); raising the thresholds once applies equally to both sides of every ratio.
std::string set_allocator() {
#if defined(__GLIBC__)
  const bool ok = mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1 && mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;
  return ok ? "allocator: glibc malloc, mmap threshold 32 MiB, trim threshold 1 GiB (both sides)"
            : "allocator: glibc malloc, mallopt failed (defaults, both sides)";
#else
  return "allocator: system default (both sides)";
#endif
}

struct ScanInputs {
  std::vector<torch::Tensor> leaves;  // u, delta, A, B, C, D, z, delta_bias
  torch::Tensor grad_out;
};

// The Mamba block's call: variable B/C (one group), D, z, delta_bias and softplus.
ScanInputs make_scan_inputs(int64_t bsz, int64_t dim, int64_t L, int64_t N) {
  torch::manual_seed(0);
  ScanInputs in;
  auto leaf = [](torch::Tensor t) { return t.set_requires_grad(true); };
  in.leaves = {leaf(torch::randn({bsz, dim, L})),        leaf(0.5 * torch::rand({bsz, dim, L}) - 2.0),
               leaf(-torch::arange(1, N + 1).repeat({dim, 1}).to(torch::kFloat32)),
               leaf(torch::randn({bsz, N, L})),          leaf(torch::randn({bsz, N, L})),
               leaf(torch::ones({dim})),                 leaf(torch::randn({bsz, dim, L})),
               leaf(0.5 * torch::rand({dim}))};
  in.grad_out = torch::randn({bsz, dim, L});
  return in;
}

template <typename Fn>
void fwd_bwd(ScanInputs& in, Fn&& scan) {
  const auto& l = in.leaves;
  torch::Tensor out = scan(l[0], l[1], l[2], l[3], l[4], l[5], l[6], l[7], true);
  out.backward(in.grad_out);
  for (auto& t : in.leaves) t.mutable_grad() = torch::Tensor();
}

void scan_rows(BenchReport& r, int64_t bsz, int64_t dim, int64_t L, int64_t N, int repeats, int ref_repeats,
               int ref_warmup) {
  const std::string shape = "(" + std::to_string(bsz) + "," + std::to_string(dim) + "," + std::to_string(L) + "," +
                            std::to_string(N) + ")";
  ScanInputs in = make_scan_inputs(bsz, dim, L, N);
  const BenchRow fused =
      time_ms("fused fwd+bwd " + shape, repeats, 2, [&] { fwd_bwd(in, ops::selective_scan); });
  const BenchRow ref =
      time_ms("reference fwd+bwd " + shape, ref_repeats, ref_warmup, [&] { fwd_bwd(in, ops::selective_scan_ref); });
  r.rows.push_back(fused);
  r.rows.push_back(ref);
  const bool rl_shape = L <= 16;
  const double ratio = ref.median / fused.median;
  r.ratios.push_back({"fused speed-up over reference " + shape, ratio, rl_shape ? ">= 20x" : "",
                      !rl_shape || ratio >= 20.0});
}

BenchRow encoder_row(const std::string& kind, int repeats) {
  models::QNetworkConfig cfg;  // paper highway preset: MLP 25 -> 256 -> 128, d_model 128, d_state 32
  cfg.encoder = kind;
  torch::manual_seed(0);
  auto enc = models::make_encoder(cfg, {25}, 8);
  const torch::Tensor x = torch::randn({64, 8, 25});
  return time_ms(kind + " encoder fwd+bwd (B 64, T 8, obs 25, d_model 128)", repeats, 3, [&] {
    enc->forward(x).sum().backward();
    for (auto& p : enc->parameters()) p.mutable_grad() = torch::Tensor();
  });
}

}  // namespace

std::vector<BenchReport> bench_scan(const BenchOptions& o) {
  if (o.device == "cuda") return bench_scan_cuda(o);
  BenchReport r;
  r.title = "Selective scan (CPU float32): fused op vs composed-op reference; Mamba vs LSTM encoder";
  r.notes.push_back(set_allocator());
  r.notes.push_back("intra-op threads: " + std::to_string(at::get_num_threads()));
  const int reps = o.quick ? 3 : o.repeats;
  scan_rows(r, 64, 256, 8, 32, reps, o.quick ? 3 : std::max(3, o.repeats / 2), 1);
  // The reference materialises several (16, 1024, 1024, 16) float tensors (about 1 GiB each) and
  // keeps every step's state for autograd: one cold run is all it gets.
  if (o.quick)
    scan_rows(r, 16, 256, 256, 16, 2, 1, 0);
  else
    scan_rows(r, 16, 1024, 1024, 16, 3, 1, 0);
  const BenchRow mamba = encoder_row("mamba", reps);
  const BenchRow lstm = encoder_row("lstm", reps);
  r.rows.push_back(mamba);
  r.rows.push_back(lstm);
  const double ratio = mamba.median / lstm.median;
  r.ratios.push_back({"mamba / lstm encoder time", ratio, "<= 1.5x", ratio <= 1.5});
  return {r};
}

}  // namespace mdqn::experiments
