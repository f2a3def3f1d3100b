// `mdqn bench scan`: the fused CPU selective scan against the composed-op reference (forward +
// backward, same process, same allocator setting), and the Mamba encoder against the LSTM encoder
// at the paper's highway shape.
#include <torch/torch.h>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <algorithm>
#include <chrono>
#include <ctime>
#include <string>
#include <utility>
#include <vector>

#include "experiments/bench/benchmarks.h"
#include "models/encoder.h"
#include "models/ops/selective_scan.h"
#include "models/ops/selective_scan/selective_scan_cpu.h"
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

// Wall-clock and process CPU time of one call of fn.
struct Sample {
  double wall_ms, cpu_ms;
};
Sample time_once(const std::function<void()>& fn) {
  timespec c0, c1;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c0);
  const auto w0 = std::chrono::steady_clock::now();
  fn();
  const auto w1 = std::chrono::steady_clock::now();
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &c1);
  return {std::chrono::duration<double, std::milli>(w1 - w0).count(),
          (c1.tv_sec - c0.tv_sec) * 1e3 + (c1.tv_nsec - c0.tv_nsec) / 1e6};
}

struct Samples {
  std::vector<double> wall, cpu;
  void add(const Sample& s) {
    wall.push_back(s.wall_ms);
    cpu.push_back(s.cpu_ms);
  }
  // The wall-clock row and the CPU-time row of these samples.
  std::pair<BenchRow, BenchRow> rows(const std::string& name) {
    return {summary_row(name, wall, "ms"), summary_row(name + " [cpu]", cpu, "ms cpu")};
  }
};

// The two sides of a ratio, sampled in turns (a_per_b samples of a, then one of b, repeats_b
// times), so that a slow spell of a shared machine (this VM's speed drifts by up to 1.7x over
// minutes) stretches both sides alike instead of whichever happened to run then.
std::pair<std::pair<BenchRow, BenchRow>, std::pair<BenchRow, BenchRow>> time_interleaved(
    const std::string& name_a, const std::function<void()>& a, int a_per_b, const std::string& name_b,
    const std::function<void()>& b, int repeats_b, int warmup) {
  for (int i = 0; i < warmup; ++i) {
    a();
    b();
  }
  Samples sa, sb;
  for (int i = 0; i < repeats_b; ++i) {
    for (int j = 0; j < a_per_b; ++j) sa.add(time_once(a));
    sb.add(time_once(b));
  }
  return {sa.rows(name_a), sb.rows(name_b)};
}

// Adds the wall and CPU rows of `a` and `b` and the ratio b / a for both clocks; `met` judges it.
void add_pair(BenchReport& r, const std::pair<BenchRow, BenchRow>& a, const std::pair<BenchRow, BenchRow>& b,
              const std::string& ratio_name, const std::string& target, const std::function<bool(double)>& met) {
  r.rows.push_back(a.first);
  r.rows.push_back(b.first);
  r.rows.push_back(a.second);
  r.rows.push_back(b.second);
  for (int clock = 0; clock < 2; ++clock) {
    const double va = clock ? a.second.median : a.first.median, vb = clock ? b.second.median : b.first.median;
    const double ratio = vb / va;
    r.ratios.push_back({ratio_name + (clock ? " [cpu]" : " [wall]"), ratio, target, met(ratio)});
  }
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
  const int per_ref = std::max(1, repeats / std::max(1, ref_repeats));
  const auto [fused, ref] = time_interleaved(
      "fused fwd+bwd " + shape, [&] { fwd_bwd(in, ops::selective_scan); }, per_ref, "reference fwd+bwd " + shape,
      [&] { fwd_bwd(in, ops::selective_scan_ref); }, ref_repeats, ref_warmup);
  const bool rl_shape = L <= 16;
  add_pair(r, fused, ref, "fused speed-up over reference " + shape, rl_shape ? ">= 20x" : "",
           [rl_shape](double x) { return !rl_shape || x >= 20.0; });
}

// The paper's highway encoder (MLP 25 -> 256 -> 128, d_model 128, d_state 32) of one kind, with
// a fwd+bwd step on a fixed (64, 8, 25) batch.
std::function<void()> encoder_step(const std::string& kind) {
  models::QNetworkConfig cfg;
  cfg.encoder = kind;
  torch::manual_seed(0);
  auto enc = models::make_encoder(cfg, {25}, 8);
  const torch::Tensor x = torch::randn({64, 8, 25});
  return [enc, x] {
    enc->forward(x).sum().backward();
    for (auto& p : enc->parameters()) p.mutable_grad() = torch::Tensor();
  };
}

}  // namespace

std::vector<BenchReport> bench_scan(const BenchOptions& o) {
  if (o.device == "cuda") return bench_scan_cuda(o);
  BenchReport r;
  r.title = "Selective scan (CPU float32): fused op vs composed-op reference; Mamba vs LSTM encoder";
  r.notes.push_back(set_allocator());
  r.notes.push_back("intra-op threads: " + std::to_string(at::get_num_threads()));
  r.notes.push_back(std::string("fused kernel: ") + ops::cpu::isa_name(ops::cpu::active_isa()) +
                    " (the widest this CPU and build have, detected at run time)");
  r.notes.push_back("[wall] = steady clock, [cpu] = this process's CPU time over the same samples");
  r.notes.push_back("the two sides of each ratio are sampled in turns, so a slow spell of the machine hits both");
  const int reps = o.quick ? 3 : repeats_or(o, 20);
  scan_rows(r, 64, 256, 8, 32, reps, o.quick ? 3 : std::max(3, reps / 2), 1);
  // A long sequence: the reference materialises several (Bsz, D, L, N) float tensors and keeps every
  // step's state for autograd, so it gets one cold run (about a minute at (16, 256, 256, 16) on 2
  // cores). At (16, 1024, 1024, 16) those are about 1 GiB each (some 12 GB, over 10 minutes): only
  // with --large.
  if (o.quick)
    scan_rows(r, 16, 128, 128, 16, 2, 1, 0);
  else
    scan_rows(r, 16, 256, 256, 16, 3, 1, 0);
  if (o.large && !o.quick) scan_rows(r, 16, 1024, 1024, 16, 3, 1, 0);
  const std::string enc = " encoder fwd+bwd (B 64, T 8, obs 25, d_model 128)";
  const auto [lstm, mamba] =
      time_interleaved("lstm" + enc, encoder_step("lstm"), 1, "mamba" + enc, encoder_step("mamba"), reps, 3);
  add_pair(r, lstm, mamba, "mamba / lstm encoder time", "<= 1.5x", [](double x) { return x <= 1.5; });
  return {r};
}

}  // namespace mdqn::experiments
