#pragma once
// Host-side helpers of the selective-scan launchers: the (lanes, states per lane) switch that turns
// the runtime geometry into kernel template arguments, the 16-byte-load eligibility mask, and the
// Launch policy that runs kernels on a stream with the launch error checked.
#if !defined(MDQN_CUDA_HOST_EMULATION)  // tests/models/cuda_host_emulation.h stands in for CUDA
#include <cuda_runtime.h>
#endif

#include <cstdint>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "models/ops/selective_scan/selective_scan_cuda.h"
#include "models/ops/selective_scan/selective_scan_kernel.cuh"

namespace mdqn::ops::cuda::detail {

// Calls f(integral_constant<W>, integral_constant<S>) for the geometry's lanes W and states per lane S.
template <typename F>
void geometry_switch(const ScanGeometry& g, F&& f) {
  const int key = g.lanes * 16 + g.states_per_lane;
  switch (key) {
    case 1 * 16 + 1: f(std::integral_constant<int, 1>{}, std::integral_constant<int, 1>{}); break;
    case 2 * 16 + 1: f(std::integral_constant<int, 2>{}, std::integral_constant<int, 1>{}); break;
    case 4 * 16 + 1: f(std::integral_constant<int, 4>{}, std::integral_constant<int, 1>{}); break;
    case 8 * 16 + 1: f(std::integral_constant<int, 8>{}, std::integral_constant<int, 1>{}); break;
    case 16 * 16 + 1: f(std::integral_constant<int, 16>{}, std::integral_constant<int, 1>{}); break;
    case 32 * 16 + 1: f(std::integral_constant<int, 32>{}, std::integral_constant<int, 1>{}); break;
    case 32 * 16 + 2: f(std::integral_constant<int, 32>{}, std::integral_constant<int, 2>{}); break;
    case 32 * 16 + 4: f(std::integral_constant<int, 32>{}, std::integral_constant<int, 4>{}); break;
    case 32 * 16 + 8: f(std::integral_constant<int, 32>{}, std::integral_constant<int, 8>{}); break;
    default:
      throw std::runtime_error("selective_scan CUDA: no kernel for " + std::to_string(g.lanes) + " lanes x " +
                               std::to_string(g.states_per_lane) + " states per lane");
  }
}

// A row may use 16-byte loads when it is unit-stride in time and every row start is 16-byte aligned.
inline bool row_vec_ok(const void* ptr, int64_t l_stride, int64_t s0, int64_t s1, int64_t s2 = 0) {
  return ptr && l_stride == 1 && reinterpret_cast<uintptr_t>(ptr) % 16 == 0 && s0 % 4 == 0 && s1 % 4 == 0 &&
         s2 % 4 == 0;
}

inline int vec_mask(const SelectiveScanParams& p) {
  int m = 0;
  if (row_vec_ok(p.u_ptr, p.u_l_stride, p.u_batch_stride, p.u_d_stride)) m |= kVecU;
  if (row_vec_ok(p.delta_ptr, p.delta_l_stride, p.delta_batch_stride, p.delta_d_stride)) m |= kVecDelta;
  if (row_vec_ok(p.z_ptr, p.z_l_stride, p.z_batch_stride, p.z_d_stride)) m |= kVecZ;
  if (row_vec_ok(p.B_ptr, p.B_l_stride, p.B_batch_stride, p.B_group_stride, p.B_n_stride)) m |= kVecB;
  if (row_vec_ok(p.C_ptr, p.C_l_stride, p.C_batch_stride, p.C_group_stride, p.C_n_stride)) m |= kVecC;
  return m;
}

#if !defined(MDQN_CUDA_HOST_EMULATION)
inline void check_launch(const char* what) {
  const cudaError_t e = cudaGetLastError();
  if (e != cudaSuccess)
    throw std::runtime_error(std::string("selective_scan CUDA: launching ") + what + " failed: " +
                             cudaGetErrorString(e));
}

// The Launch policy of the launchers (selective_scan_{fwd,bwd}_launch.cuh): each kernel on `stream`,
// its launch error checked. tests/models/cuda_host_emulation.h has the host-threads one. Params come
// from the kernel alone (decay_t<Params>, already decayed, is a non-deduced context), so the
// arguments convert to its parameters as a call would: a backward params struct to the forward's,
// nullptr to float*.
struct StreamLaunch {
  CUstream_st* stream;
  template <class... Params>
  void operator()(const char* name, void (*kernel)(Params...), dim3 grid, unsigned threads,
                  std::decay_t<Params>... args) const {
    kernel<<<grid, threads, 0, stream>>>(args...);
    check_launch(name);
  }
};
#endif

inline unsigned fwd_blocks(const SelectiveScanParams& p, const ScanGeometry& g) {
  const int64_t rows = p.batch * p.dim;
  return static_cast<unsigned>((rows + g.rows_per_pass - 1) / g.rows_per_pass);
}

}  // namespace mdqn::ops::cuda::detail
