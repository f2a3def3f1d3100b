#pragma once
// The forward's launch sequence, written once: which kernel instance runs, over which grid, with
// which 16-byte-vector mask. A Launch policy carries it out (selective_scan_launch.cuh): StreamLaunch
// launches on a CUDA stream (launch_fwd_f32), the emulated tests' policy runs the same kernels' source
// on host threads, so those tests check these choices too and not a copy of them.
#include "models/ops/selective_scan/selective_scan_chunked.cuh"
#include "models/ops/selective_scan/selective_scan_kernel.cuh"
#include "models/ops/selective_scan/selective_scan_launch.cuh"
#include "models/ops/selective_scan/selective_scan_rows.cuh"

namespace mdqn::ops::cuda::detail {

// What launch_fwd_f32 decides before launching: the kernel and, for the two long-sequence kernels,
// which of their compiled instances (fwd_kernel_for, chunked_fwd_variant, rows_fwd_poly).
struct FwdChoice {
  FwdKernel kernel = FwdKernel::kSequential;
  int chunked_variant = kChunkedFwdVariant;
  bool rows_poly = kRowsFwdPoly;
};

// Calls f(CkCfgV{}) for chunked mapping v (0 .. kChunkedFwdVariants - 1; others take CkCfg0).
template <class F>
void with_chunked_cfg(int v, F&& f) {
  switch (v) {
    case 1: f(CkCfg1{}); break;
    case 2: f(CkCfg2{}); break;
    case 3: f(CkCfg3{}); break;
    case 4: f(CkCfg4{}); break;
    case 5: f(CkCfg5{}); break;
    case 6: f(CkCfg6{}); break;
    case 7: f(CkCfg7{}); break;
    case 8: f(CkCfg8{}); break;
    case 9: f(CkCfg9{}); break;
    case 10: f(CkCfg10{}); break;
    case 11: f(CkCfg11{}); break;
    case 12: f(CkCfg12{}); break;
    case 13: f(CkCfg13{}); break;
    case 14: f(CkCfg14{}); break;
    case 15: f(CkCfg15{}); break;
    case 16: f(CkCfg16{}); break;
    case 17: f(CkCfg17{}); break;
    case 18: f(CkCfg18{}); break;
    case 19: f(CkCfg19{}); break;
    case 20: f(CkCfg20{}); break;
    case 21: f(CkCfg21{}); break;
    default: f(CkCfg0{}); break;
  }
}

// The chunked kernel for mapping Cfg; blocks of one (batch, group) never span two groups.
template <class Cfg, class Launch>
void run_chunked_fwd(const SelectiveScanParams& p, int vec, Launch& launch) {
  const auto kernel = &scan_fwd_chunked_kernel<Cfg>;
  if constexpr (Cfg::kMaxShared) {
    static const bool carveout = (launch.prefer_shared(kernel), true);
    (void)carveout;
  }
  const int64_t tiles = (p.dim_per_group + Cfg::kRows - 1) / Cfg::kRows;
  launch("scan_fwd_chunked_kernel", kernel, dim3(static_cast<unsigned>(p.ngroups * tiles), static_cast<unsigned>(p.batch)),
         Cfg::kThreads, p, vec, tiles);
}

template <int kN, int kPoly, class Launch>
void run_rows_fwd(const SelectiveScanParams& p, int vec, Launch& launch) {
  const int64_t tiles = (p.dim_per_group + kRwThreads - 1) / kRwThreads;
  launch("scan_fwd_rows_kernel", scan_fwd_rows_kernel<kN, kPoly>,
         dim3(static_cast<unsigned>(p.ngroups * tiles), static_cast<unsigned>(p.batch)), kRwThreads, p, vec, tiles);
}

template <class Launch>
void run_fwd_f32(const SelectiveScanParams& p, const FwdChoice& c, Launch&& launch) {
  if (p.batch * p.dim == 0 || p.seqlen == 0) return;
  int vec = vec_mask(p);
  // The rows and chunked kernels store 16-byte vectors of out where its rows allow.
  if (c.kernel != FwdKernel::kSequential && row_vec_ok(p.out_ptr, p.out_l_stride, p.out_batch_stride, p.out_d_stride))
    vec |= kVecOut;
  if (c.kernel == FwdKernel::kRows) {
    if (p.dstate <= 4) run_rows_fwd<4, 0>(p, vec, launch);
    else if (p.dstate <= 8) c.rows_poly ? run_rows_fwd<8, 2>(p, vec, launch) : run_rows_fwd<8, 0>(p, vec, launch);
    else c.rows_poly ? run_rows_fwd<16, 3>(p, vec, launch) : run_rows_fwd<16, 0>(p, vec, launch);
    return;
  }
  if (c.kernel == FwdKernel::kChunked) {
    with_chunked_cfg(c.chunked_variant, [&](auto cfg) { run_chunked_fwd<decltype(cfg)>(p, vec, launch); });
    return;
  }
  const ScanGeometry g = scan_geometry(p);
  geometry_switch(g, [&](auto w, auto s) {
    constexpr int W = decltype(w)::value, S = decltype(s)::value, KT = fwd_chunk_for(S);
    launch("scan_fwd_kernel", scan_fwd_kernel<W, S, KT, false>, dim3(fwd_blocks(p, g)), kScanThreads, p, vec,
           nullptr, (p.seqlen + KT - 1) / KT);
  });
}

}  // namespace mdqn::ops::cuda::detail
