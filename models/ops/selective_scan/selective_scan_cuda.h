#pragma once
// CUDA side of ops::selective_scan, float32: the launchers (defined in the .cu files) and the entry
// points the device dispatch in selective_scan.cpp calls. No ATen or CUDA header here, so the .cu
// files, the glue .cpp and a CPU-only build can all include it.
#include <cstdint>
#include <optional>

#include "models/ops/selective_scan/selective_scan_params.h"

struct CUstream_st;  // cudaStream_t is CUstream_st*

namespace mdqn::ops::cuda {

/// Thread mapping shared by the forward and backward kernels: a (batch, channel) row is `lanes`
/// threads, each owning `states_per_lane` of the N states; time runs sequentially in chunks of
/// `chunk` steps held in registers.
struct ScanGeometry {
  int lanes = 1;            ///< threads per row: min(32, next power of two >= N)
  int states_per_lane = 1;  ///< 1, 2, 4 or 8 (N up to 256)
  int chunk = 16;           ///< time steps per register tile; also the backward's checkpoint spacing
  int rows_per_pass = 1;    ///< rows per 256-thread block
  int64_t n_chunks = 1;     ///< ceil(seqlen / chunk)
  int64_t tiles_per_group = 1;  ///< backward blocks per (batch, group); >1 needs a dB/dC reduction pass
};

constexpr int kScanThreads = 256;  ///< threads per block of every scan kernel

/// The geometry the kernels use for this problem size.
inline ScanGeometry scan_geometry(const SelectiveScanParams& p) {
  ScanGeometry g;
  while (g.lanes < p.dstate && g.lanes < 32) g.lanes *= 2;
  while (g.lanes * g.states_per_lane < p.dstate) g.states_per_lane *= 2;
  // Register tiles of chunk x states_per_lane = 8 floats (16 at 8 states) keep the backward in
  // registers; longer tiles spilled or halved the resident blocks.
  g.chunk = g.states_per_lane >= 4 ? 2 : 8 / g.states_per_lane;
  g.rows_per_pass = kScanThreads / g.lanes;
  g.n_chunks = (p.seqlen + g.chunk - 1) / g.chunk;
  g.tiles_per_group = (p.dim_per_group + g.rows_per_pass - 1) / g.rows_per_pass;
  return g;
}

/// Element counts (float32) of the backward's device scratch buffers; a zero count needs no buffer.
struct ScanBwdWorkspaceSizes {
  int64_t states = 0;   ///< chunk-entry states, (batch, dim, n_chunks - 1, dstate)
  int64_t bc_part = 0;  ///< each of dB / dC per-tile partials, (batch, ngroups, tiles, dstate, seqlen)
  int64_t row_part = 0; ///< dA partials (batch, dim, dstate); dD, ddelta_bias partials are batch*dim
};
inline ScanBwdWorkspaceSizes bwd_workspace_sizes(const SelectiveScanBwdParams& p) {
  const ScanGeometry g = scan_geometry(p);
  ScanBwdWorkspaceSizes s;
  s.states = p.batch * p.dim * (g.n_chunks - 1) * p.dstate;
  if (g.tiles_per_group > 1) s.bc_part = p.batch * p.ngroups * g.tiles_per_group * p.dstate * p.seqlen;
  s.row_part = p.batch * p.dim * p.dstate;
  return s;
}

/// Pointers into the scratch buffers sized by bwd_workspace_sizes (null where a size is zero).
struct ScanBwdWorkspace {
  float* states = nullptr;
  float* dB_part = nullptr;
  float* dC_part = nullptr;
  float* dA_part = nullptr;      ///< (batch, dim, dstate)
  float* dD_part = nullptr;      ///< (batch, dim); used when p.dD_ptr is set
  float* ddelta_bias_part = nullptr;  ///< (batch, dim); used when p.ddelta_bias_ptr is set
};

/// Shortest sequence the forward runs on the chunked kernel (N <= 16); shorter ones, the RL regime,
/// run the per-row sequential kernel. The chunked kernel ties with it at L = 16 and is 2.2x faster at
/// L = 32 (docs/performance.md, GPU).
constexpr int64_t kChunkedFwdMinLen = 32;

/// The two forward kernels: the per-row sequential one (short sequences, any N) and the
/// time-parallel chunked one (long sequences, N <= 16).
enum class FwdKernel { kSequential, kChunked };
/// The kernel launch_fwd_f32 takes for `p`: the chunked one from kChunkedFwdMinLen steps where
/// N <= 16 and batch <= 65535, else the sequential one (or the one force_fwd_kernel set, within the
/// chunked kernel's limits).
FwdKernel fwd_kernel_for(const SelectiveScanParams& p);
/// For tests: every later forward takes `kernel` where its limits allow (nullopt: the shape rule
/// again). Process-wide; not for use while another thread runs the op.
void force_fwd_kernel(std::optional<FwdKernel> kernel);

/// Launches the forward on `stream`. Every pointer is float32 device memory. Throws
/// std::runtime_error naming the CUDA error if a launch fails.
void launch_fwd_f32(const SelectiveScanParams& p, CUstream_st* stream);

/// Launches the backward (checkpoint pass, gradient pass, fixed-order reductions) on `stream`.
/// Gradient outputs must be contiguous; no atomics, so repeated calls give identical bits.
void launch_bwd_f32(const SelectiveScanBwdParams& p, const ScanBwdWorkspace& ws, CUstream_st* stream);

/// Entry points for the dispatch: run on `device`'s current stream under a device guard, with the
/// scratch buffers taken from the caching allocator. Only defined when MDQN_HAS_CUDA_OPS.
void selective_scan_fwd(const SelectiveScanParams& p, int device);
void selective_scan_bwd(const SelectiveScanBwdParams& p, int device);

}  // namespace mdqn::ops::cuda
