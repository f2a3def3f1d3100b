// `mdqn bench scan-cuda`: the fused CUDA selective scan against the composed-op reference on the
// same GPU, forward and forward+backward, at the RL shapes and at a long-sequence shape
// (16, 2048, 4096, 16), with the bandwidth achieved against the minimum HBM traffic of the call.
// Host clock around many calls and a device sync: at RL sizes launch overhead is part of what a
// training step pays.
#include <algorithm>
#include <functional>
#include <vector>
#include <cmath>
#include <cstdio>
#include <string>

#include <torch/csrc/autograd/functions/utils.h>

#include "experiments/bench/benchmarks.h"
#include "models/ops/selective_scan.h"
#include "models/ops/selective_scan/selective_scan_ref.h"

namespace mdqn::experiments {
namespace {

struct ScanShape {
  int64_t Bsz, D, L, N;
  std::string label() const {
    return "(" + std::to_string(Bsz) + "," + std::to_string(D) + "," + std::to_string(L) + "," + std::to_string(N) +
           ")";
  }
};

// Minimum HBM bytes of one call as mamba-ssm's kernels move them, float32, G = 1, z present. Forward:
// u, delta, z read and out, out_z written (five (Bsz, D, L) arrays), B and C read, the state at the
// end of every 2048-step chunk saved (n_c = ceil(L / 2048); 8 bytes per (b, d, n, chunk)), A, D and
// delta_bias read. Backward: five (Bsz, D, L) arrays read and du, ddelta, dz written, B and C read,
// dB and dC written twice (partials, then their sum), the saved states read.
double fwd_bytes(const ScanShape& s) {
  const double nc = std::ceil(s.L / 2048.0);
  return 4.0 * s.Bsz * s.L * s.D * 5 + 2 * 4.0 * s.Bsz * s.N * s.L + 8.0 * s.Bsz * s.D * s.N * nc + 4.0 * s.D * (s.N + 2);
}
double bwd_bytes(const ScanShape& s) {
  const double nc = std::ceil(s.L / 2048.0);
  return 4.0 * s.Bsz * s.L * s.D * 5 + 4.0 * s.Bsz * s.L * s.D * 3 + 2 * 4.0 * s.Bsz * s.N * s.L +
         2 * 2 * 4.0 * s.Bsz * s.N * s.L + 8.0 * s.Bsz * s.D * s.N * (nc - 1);
}

// Median milliseconds per call: `inner` calls between device syncs, `repeats` such samples.
BenchRow time_cuda(const std::string& name, int repeats, int inner, const std::function<void()>& fn) {
  cuda_ms_per_call(3, fn);  // warm-up
  std::vector<double> ms;
  for (int r = 0; r < repeats; ++r) ms.push_back(cuda_ms_per_call(inner, fn));
  return summary_row(name, ms, "ms");
}

// Alternating rounds, `inner_a` calls of a then `inner_b` calls of b, each round between device syncs:
// the median over rounds of b's time per call over a's, and the medians of each side's time per
// call. The RL rows are host-bound, and on the GPU machines the host's speed drifts within a run (a
// row's max is up to 1.8x its min): a ratio of two medians measured one after the other moves with
// that drift, one of paired rounds much less.
struct Paired {
  double ratio, a_ms, b_ms;
  std::vector<double> ta, tb;  // each round's time per call of a and of b
};
Paired paired_ratio(int rounds, int inner_a, int inner_b, const std::function<void()>& a,
                    const std::function<void()>& b) {
  cuda_ms_per_call(3, a), cuda_ms_per_call(1, b);  // warm-up
  std::vector<double> ratios, ta, tb;
  for (int r = 0; r < rounds; ++r) {
    ta.push_back(cuda_ms_per_call(inner_a, a));
    tb.push_back(cuda_ms_per_call(inner_b, b));
    ratios.push_back(tb.back() / ta.back());
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  return {median(ratios), median(ta), median(tb), ta, tb};
}

// " a1/b1 a2/b2 ...", three significant digits each.
std::string round_list(const std::vector<double>& a, const std::vector<double>& b) {
  std::string out;
  char buf[64];
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) {
    std::snprintf(buf, sizeof buf, " %.3g/%.3g", a[i], b[i]);
    out += buf;
  }
  return out;
}

struct Inputs {
  torch::Tensor u, delta, A, B, C, D, z, bias, g;
};

Inputs make(const ScanShape& s, bool grad) {
  const auto o = torch::TensorOptions().device(torch::kCUDA).dtype(torch::kFloat32);
  Inputs in;
  in.u = torch::randn({s.Bsz, s.D, s.L}, o);
  in.delta = 0.5 * torch::rand({s.Bsz, s.D, s.L}, o) - 4.0;
  in.A = -torch::arange(1, s.N + 1, o).repeat({s.D, 1});
  in.B = torch::randn({s.Bsz, s.N, s.L}, o);
  in.C = torch::randn({s.Bsz, s.N, s.L}, o);
  in.D = torch::ones({s.D}, o);
  in.z = torch::randn({s.Bsz, s.D, s.L}, o);
  in.bias = torch::rand({s.D}, o) - 4.0;
  in.g = torch::randn({s.Bsz, s.D, s.L}, o);
  if (grad)
    for (torch::Tensor* t : {&in.u, &in.delta, &in.A, &in.B, &in.C, &in.D, &in.z, &in.bias}) t->requires_grad_(true);
  return in;
}

using ScanFn = torch::Tensor (*)(const torch::Tensor&, const torch::Tensor&, const torch::Tensor&, const torch::Tensor&,
                                 const torch::Tensor&, const c10::optional<torch::Tensor>&,
                                 const c10::optional<torch::Tensor>&, const c10::optional<torch::Tensor>&, bool);

torch::Tensor call(ScanFn f, const Inputs& in) { return f(in.u, in.delta, in.A, in.B, in.C, in.D, in.z, in.bias, true); }

void zero_grads(Inputs& in) {
  for (torch::Tensor* t : {&in.u, &in.delta, &in.A, &in.B, &in.C, &in.D, &in.z, &in.bias})
    if (t->grad().defined()) t->mutable_grad() = torch::Tensor();
}

// The autograd engine's share of an 8-input op: a node of the fused op's inputs whose backward only
// allocates their gradients (one torch::empty each, as the fused backward's GradPool carves them).
struct NoopBackward : public torch::autograd::Node {
  std::vector<torch::Tensor> like;
  torch::autograd::variable_list apply(torch::autograd::variable_list&&) override {
    torch::autograd::variable_list g;
    for (const torch::Tensor& t : like) g.push_back(torch::empty_like(t));
    return g;
  }
};

torch::Tensor noop_node(const Inputs& in) {
  const std::vector<torch::Tensor> ins{in.u, in.delta, in.A, in.B, in.C, in.D, in.z, in.bias};
  torch::Tensor out = torch::empty_like(in.u);
  auto node = std::shared_ptr<NoopBackward>(new NoopBackward(), torch::autograd::deleteNode);
  node->set_next_edges(torch::autograd::collect_next_edges(ins));
  node->like = ins;
  torch::autograd::set_history(out, node);
  return out;
}

}  // namespace

std::vector<BenchReport> bench_scan_cuda(const BenchOptions& o) {
  BenchReport r;
  r.title = "selective scan on CUDA: fused kernels vs composed-op reference (float32, z, D, bias, softplus)";
  if (!torch::cuda::is_available()) {
    r.notes.push_back("no CUDA device: nothing measured");
    return {r};
  }
  const int reps = o.quick ? 3 : std::max(3, repeats_or(o, 20));
  {  // the measured copy ceiling: bytes read + written by a 1 GiB device-to-device copy
    torch::Tensor a = torch::empty({1 << 28}, torch::TensorOptions().device(torch::kCUDA));
    torch::Tensor b = torch::empty_like(a);
    const BenchRow c = time_cuda("copy", reps, 5, [&] { b.copy_(a); });
    r.notes.push_back("device copy bandwidth: " + std::to_string(2.0 * a.numel() * 4 / (c.median * 1e-3) / 1e12) +
                      " TB/s (H100 SXM peak 3.35, H200 4.8)");
  }
  {  // Host-side floors at RL sizes, where launches and the autograd engine dominate: the fused op at
     // a shape whose kernels cost nearly nothing, and the cheapest autograd op on CUDA.
    const ScanShape tiny{1, 8, 8, 32};
    Inputs nog = make(tiny, false), wg = make(tiny, true);
    r.rows.push_back(time_cuda("floor: fused fwd " + tiny.label(), reps, 50, [&] {
      torch::NoGradGuard ng;
      call(mdqn::ops::selective_scan, nog);
    }));
    r.rows.push_back(time_cuda("floor: fused fwd with its autograd node, no bwd " + tiny.label(), reps, 50, [&] {
      (void)call(mdqn::ops::selective_scan, wg);
    }));
    r.rows.push_back(time_cuda("floor: fused fwd+bwd " + tiny.label(), reps, 50, [&] {
      zero_grads(wg);
      call(mdqn::ops::selective_scan, wg).backward(wg.g);
    }));
    r.rows.push_back(time_cuda("floor: 8-input autograd node that only allocates its gradients, fwd+bwd " +
                                   tiny.label(), reps, 50, [&] {
      zero_grads(wg);
      noop_node(wg).backward(wg.g);
    }));
    r.rows.push_back(time_cuda("floor: u * 2 fwd+bwd (one autograd node) " + tiny.label(), reps, 50, [&] {
      zero_grads(wg);
      (wg.u * 2).backward(wg.g);
    }));
    r.rows.push_back(time_cuda("floor: torch::empty_like " + tiny.label(), reps, 50, [&] {
      (void)torch::empty_like(nog.u);
    }));
  }
  for (const ScanShape& s : {ScanShape{64, 256, 8, 32}, ScanShape{64, 128, 10, 16}, ScanShape{16, 2048, 4096, 16}}) {
    const bool big = s.L > 1000;
    const int inner = big ? 1 : 50;
    const int rreps = big ? std::max(3, reps / 4) : reps;
    Inputs nog = make(s, false), wg = make(s, true);
    // One forward (no autograd node), or one forward and backward into fresh gradients, of op f.
    const auto fwd = [&](ScanFn f) -> std::function<void()> {
      return [&, f] {
        torch::NoGradGuard ng;
        call(f, nog);
      };
    };
    const auto fwd_bwd = [&](ScanFn f) -> std::function<void()> {
      return [&, f] {
        zero_grads(wg);
        call(f, wg).backward(wg.g);
      };
    };
    BenchRow fused_f = time_cuda("fused fwd " + s.label(), reps, inner, fwd(mdqn::ops::selective_scan));
    BenchRow fused_fb = time_cuda("fused fwd+bwd " + s.label(), reps, inner, fwd_bwd(mdqn::ops::selective_scan));
    BenchRow ref_f = time_cuda("reference fwd " + s.label(), rreps, big ? 1 : 5, fwd(mdqn::ops::selective_scan_ref));
    r.rows.push_back(fused_f);
    r.rows.push_back(fused_fb);
    r.rows.push_back(ref_f);
    if (big) r.ratios.push_back({"fwd speed-up over reference " + s.label(), ref_f.median / fused_f.median, "", true});
    if (!big) {
      // The reference backward differentiates L select() calls, each writing a full-size gradient: at
      // L = 4096 that is hours of work, so it is timed only at the RL shapes.
      BenchRow ref_fb = time_cuda("reference fwd+bwd " + s.label(), rreps, 5, fwd_bwd(mdqn::ops::selective_scan_ref));
      r.rows.push_back(ref_fb);
      // The rows' medians, measured one after the other, for reference; the targets are checked on
      // paired rounds (paired_ratio).
      r.ratios.push_back({"fwd speed-up, row medians " + s.label(), ref_f.median / fused_f.median, "", true});
      r.ratios.push_back({"fwd+bwd speed-up, row medians " + s.label(), ref_fb.median / fused_fb.median, "", true});
      const Paired pf = paired_ratio(reps, inner, 5, fwd(mdqn::ops::selective_scan), fwd(mdqn::ops::selective_scan_ref));
      const Paired pfb =
          paired_ratio(reps, inner, 5, fwd_bwd(mdqn::ops::selective_scan), fwd_bwd(mdqn::ops::selective_scan_ref));
      r.notes.push_back("paired fwd+bwd rounds " + s.label() + ", ms per call, fused / reference:" +
                        round_list(pfb.ta, pfb.tb));
      for (const auto& [what, q] : {std::pair<const char*, const Paired&>{"fwd", pf}, {"fwd+bwd", pfb}}) {
        r.rows.push_back({std::string("paired rounds: fused ") + what + " " + s.label(), q.a_ms, q.a_ms, q.a_ms, "ms", reps});
        r.rows.push_back({std::string("paired rounds: reference ") + what + " " + s.label(), q.b_ms, q.b_ms, q.b_ms, "ms",
                          reps});
      }
      r.ratios.push_back({"fwd speed-up over reference, paired rounds " + s.label(), pf.ratio, ">= 20x", pf.ratio >= 20});
      r.ratios.push_back(
          {"fwd+bwd speed-up over reference, paired rounds " + s.label(), pfb.ratio, ">= 20x", pfb.ratio >= 20});
    }
    const double bw_f = fwd_bytes(s) / (fused_f.median * 1e-3) / 1e12;
    const double bwd_ms = fused_fb.median - fused_f.median;
    r.rows.push_back({"fused fwd bandwidth (minimum bytes) " + s.label(), bw_f, bw_f, bw_f, "TB/s", reps});
    r.rows.push_back({"fused bwd bandwidth (minimum bytes, fwd+bwd - fwd) " + s.label(),
                      bwd_bytes(s) / (bwd_ms * 1e-3) / 1e12, 0, 0, "TB/s", reps});
    if (big) {  // the card is named in the log (nvidia-smi); both datasheet peaks are given
      r.ratios.push_back({"fwd bandwidth / H100 SXM peak 3.35 TB/s " + s.label(), bw_f / 3.35, ">= 0.6 (H100)",
                          bw_f / 3.35 >= 0.6});
      r.ratios.push_back({"fwd bandwidth / H200 peak 4.8 TB/s " + s.label(), bw_f / 4.8, ">= 0.6 (H200)",
                          bw_f / 4.8 >= 0.6});
    }
  }
  return {r};
}

}  // namespace mdqn::experiments
