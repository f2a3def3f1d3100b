// Forward launcher of the float32 selective scan. Two kernels (spec §5.9): short sequences (the RL
// regime) run the per-row sequential kernel of selective_scan_kernel.cuh; long ones the time-parallel
// chunked kernel of selective_scan_chunked.cuh, which needs N <= 16.
#include <cstdlib>
#include <cstring>

#include "models/ops/selective_scan/selective_scan_chunked.cuh"
#include "models/ops/selective_scan/selective_scan_launch.cuh"

namespace mdqn::ops::cuda {

bool use_chunked_fwd(const SelectiveScanParams& p) {
  if (p.dstate > detail::kCkNMax || p.batch > 65535) return false;
  // MDQN_SCAN_FWD=seq|chunked forces a kernel: the benchmark's threshold sweep and the tests that
  // run the chunked kernel at short lengths use it. Read per call (a getenv is far below a launch).
  if (const char* f = std::getenv("MDQN_SCAN_FWD"); f && *f) {
    if (std::strcmp(f, "chunked") == 0) return true;
    if (std::strcmp(f, "seq") == 0) return false;
  }
  return p.seqlen >= kChunkedFwdMinLen;
}

namespace {

// The chunked kernel for mapping Cfg; blocks of one (batch, group) never span two groups.
template <class Cfg>
void launch_chunked(const SelectiveScanParams& p, int vec, CUstream_st* stream) {
  static const bool carveout = [] {  // 3-4 blocks per SM need most of the SM's memory as shared
    if (Cfg::kMinBlocks > 2)
      cudaFuncSetAttribute(detail::scan_fwd_chunked_kernel<Cfg>, cudaFuncAttributePreferredSharedMemoryCarveout,
                           cudaSharedmemCarveoutMaxShared);
    return true;
  }();
  (void)carveout;
  const int64_t tiles = (p.dim_per_group + Cfg::kRows - 1) / Cfg::kRows;
  const dim3 grid(static_cast<unsigned>(p.ngroups * tiles), static_cast<unsigned>(p.batch));
  detail::scan_fwd_chunked_kernel<Cfg><<<grid, Cfg::kThreads, 0, stream>>>(p, vec, tiles);
}

}  // namespace

int chunked_fwd_variant() {
  if (const char* v = std::getenv("MDQN_SCAN_CK_VARIANT"); v && *v >= '0' && *v <= '2' && !v[1]) return *v - '0';
  return kChunkedFwdVariant;
}

void launch_fwd_f32(const SelectiveScanParams& p, CUstream_st* stream) {
  if (p.batch * p.dim == 0 || p.seqlen == 0) return;
  int vec = detail::vec_mask(p);
  if (use_chunked_fwd(p)) {
    if (detail::row_vec_ok(p.out_ptr, p.out_l_stride, p.out_batch_stride, p.out_d_stride)) vec |= detail::kVecOut;
    switch (chunked_fwd_variant()) {
      case 1: launch_chunked<detail::CkCfg1>(p, vec, stream); break;
      case 2: launch_chunked<detail::CkCfg2>(p, vec, stream); break;
      default: launch_chunked<detail::CkCfg0>(p, vec, stream); break;
    }
    detail::check_launch("scan_fwd_chunked_kernel");
    return;
  }
  const ScanGeometry g = scan_geometry(p);
  detail::geometry_switch(g, [&](auto w, auto s) {
    constexpr int W = decltype(w)::value, S = decltype(s)::value;
    constexpr int KT = detail::fwd_chunk_for(S);
    detail::scan_fwd_kernel<W, S, KT, false>
        <<<detail::fwd_blocks(p, g), kScanThreads, 0, stream>>>(p, vec, nullptr, (p.seqlen + KT - 1) / KT);
  });
  detail::check_launch("scan_fwd_kernel");
}

}  // namespace mdqn::ops::cuda
