// Forward launcher of the float32 selective scan. Three kernels (spec §5.9): short sequences (the RL
// regime) run the per-row sequential kernel of selective_scan_kernel.cuh; long ones with N <= 16 the
// one-thread-per-row kernel of selective_scan_rows.cuh when there are rows enough to fill the GPU
// (once kRowsFwdByDefault is on), else the time-parallel chunked kernel of selective_scan_chunked.cuh.
#include <cstdlib>
#include <cstring>

#include "models/ops/selective_scan/selective_scan_chunked.cuh"
#include "models/ops/selective_scan/selective_scan_launch.cuh"
#include "models/ops/selective_scan/selective_scan_rows.cuh"

namespace mdqn::ops::cuda {

FwdKernel fwd_kernel_for(const SelectiveScanParams& p, int sm_count) {
  if (p.dstate > detail::kCkNMax || p.batch > 65535) return FwdKernel::kSequential;
  // MDQN_SCAN_FWD=seq|chunked|rows forces a kernel: the benchmark's kernel comparisons and the tests
  // that run every kernel at every length use it. Read per call (a getenv is far below a launch).
  if (const char* f = std::getenv("MDQN_SCAN_FWD"); f && *f) {
    if (std::strcmp(f, "chunked") == 0) return FwdKernel::kChunked;
    if (std::strcmp(f, "rows") == 0) return FwdKernel::kRows;
    if (std::strcmp(f, "seq") == 0) return FwdKernel::kSequential;
  }
  if (p.seqlen < kChunkedFwdMinLen) return FwdKernel::kSequential;
  const bool wide = p.batch * p.dim >= kRowsFwdMinRowsPerSm * sm_count;
  return kRowsFwdByDefault && wide ? FwdKernel::kRows : FwdKernel::kChunked;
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

template <int kN, int kPoly>
void launch_rows(const SelectiveScanParams& p, int vec, CUstream_st* stream) {
  const int64_t tiles = (p.dim_per_group + detail::kRwThreads - 1) / detail::kRwThreads;
  const dim3 grid(static_cast<unsigned>(p.ngroups * tiles), static_cast<unsigned>(p.batch));
  detail::scan_fwd_rows_kernel<kN, kPoly><<<grid, detail::kRwThreads, 0, stream>>>(p, vec, tiles);
}

// The current device's SM count, asked once per device.
int current_sm_count() {
  static int cached[64] = {};
  int dev = 0;
  if (cudaGetDevice(&dev) != cudaSuccess || dev < 0 || dev >= 64) return 132;
  if (cached[dev] == 0) {
    int n = 0;
    cached[dev] = cudaDeviceGetAttribute(&n, cudaDevAttrMultiProcessorCount, dev) == cudaSuccess && n > 0 ? n : 132;
  }
  return cached[dev];
}

}  // namespace

int chunked_fwd_variant() {
  if (const char* v = std::getenv("MDQN_SCAN_CK_VARIANT"); v && *v >= '0' && *v <= '2' && !v[1]) return *v - '0';
  return kChunkedFwdVariant;
}

bool rows_fwd_poly() {
  if (const char* v = std::getenv("MDQN_SCAN_RW_POLY"); v && (*v == '0' || *v == '1') && !v[1]) return *v == '1';
  return kRowsFwdPoly;
}

void launch_fwd_f32(const SelectiveScanParams& p, CUstream_st* stream) {
  if (p.batch * p.dim == 0 || p.seqlen == 0) return;
  int vec = detail::vec_mask(p);
  const FwdKernel kernel = fwd_kernel_for(p, current_sm_count());
  // The rows and chunked kernels store 16-byte vectors of out where its rows allow.
  if (kernel != FwdKernel::kSequential &&
      detail::row_vec_ok(p.out_ptr, p.out_l_stride, p.out_batch_stride, p.out_d_stride))
    vec |= detail::kVecOut;
  if (kernel == FwdKernel::kRows) {
    const bool poly = rows_fwd_poly();
    if (p.dstate <= 4) launch_rows<4, 0>(p, vec, stream);
    else if (p.dstate <= 8) poly ? launch_rows<8, 2>(p, vec, stream) : launch_rows<8, 0>(p, vec, stream);
    else poly ? launch_rows<16, 3>(p, vec, stream) : launch_rows<16, 0>(p, vec, stream);
    detail::check_launch("scan_fwd_rows_kernel");
    return;
  }
  if (kernel == FwdKernel::kChunked) {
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
