#pragma once
// Device helpers of the chunked long-sequence forward (selective_scan_chunked.cuh): hardware exp2,
// a cheaper softplus, cp.async wrappers, the bank-conflict padding of the B/C tiles and a guarded
// vector store.
#if !defined(MDQN_CUDA_HOST_EMULATION)  // tests/models/cuda_host_emulation.h stands in for CUDA
#include <cuda_runtime.h>
#endif

#include <cstdint>

#include "models/ops/selective_scan/selective_scan_kernel.cuh"  // kLog2e

namespace mdqn::ops::cuda::detail {

constexpr int kCkTile = 128;  // steps of B/C per staged shared-memory tile
constexpr int kCkNMax = 16;   // states held in shared memory (N <= 16)
constexpr int kCkRowPad = kCkTile + kCkTile / 8;
// 4 floats of padding per 32: with 8 lanes per channel, a quarter-warp reads eight 32-byte runs,
// which without it would put lanes 0 and 4 on the same banks.
__host__ __device__ constexpr int ck_pad(int t) { return t + (t / 32) * 4; }

// The MUFU unit's exp2, log2 and reciprocal with subnormals flushed. __expf, __logf and __fdividef
// compile to the non-ftz forms, which wrap each MUFU op in a compare and one or two rescaling
// multiplies (SASS of the chunked kernel): 3 instructions more per call, 4 calls per step.
#if !defined(MDQN_CUDA_HOST_EMULATION)
__device__ __forceinline__ float ex2_approx(float x) {
  float y;
  asm("ex2.approx.ftz.f32 %0, %1;" : "=f"(y) : "f"(x));
  return y;
}
__device__ __forceinline__ float lg2_approx(float x) {
  float y;
  asm("lg2.approx.ftz.f32 %0, %1;" : "=f"(y) : "f"(x));
  return y;
}
__device__ __forceinline__ float rcp_approx(float x) {
  float y;
  asm("rcp.approx.ftz.f32 %0, %1;" : "=f"(y) : "f"(x));
  return y;
}
#endif

constexpr float kLn2 = 0.6931471805599453f;

// Thresholded softplus with hardware exp/log: log1pf costs ~25 instructions per step, a large share
// of the whole forward at N = 16. Below -5, 1 + e loses e's low bits, so use log1p's series there.
// (e flushes to 0 below x = -87: softplus 0 instead of a subnormal.)
__device__ __forceinline__ float softplus_fast(float x) {
  const float e = ex2_approx(x * kLog2e);
  const float s = x > -5.f ? lg2_approx(1.f + e) * kLn2 : e * (1.f - e * (0.5f - e * (1.f / 3.f)));
  return x > 20.f ? x : s;
}

// The gate z sigmoid(z) = z / (1 + e^-z); for z < -88, e^-z = inf and the reciprocal 0.
__device__ __forceinline__ float silu_fast(float z) { return z * rcp_approx(1.f + ex2_approx(-z * kLog2e)); }

#if !defined(MDQN_CUDA_HOST_EMULATION)
__device__ __forceinline__ void cp_async16(float* smem, const float* gmem) {
  const unsigned s = static_cast<unsigned>(__cvta_generic_to_shared(smem));
  asm volatile("cp.async.cg.shared.global [%0], [%1], 16;" ::"r"(s), "l"(gmem) : "memory");
}
__device__ __forceinline__ void cp_async_commit() { asm volatile("cp.async.commit_group;" ::: "memory"); }
__device__ __forceinline__ void cp_async_wait_prev() { asm volatile("cp.async.wait_group 1;" ::: "memory"); }
#endif

#if !defined(MDQN_CUDA_HOST_EMULATION)
// One 16-byte global store. Assigning a make_float4 through a float4* compiled to four 4-byte
// st.global.f32 here (PTX of the chunked kernel; ncu: 4 of each sector's 32 bytes per request).
__device__ __forceinline__ void st_global_v4(float* p, float a, float b, float c, float d) {
  asm volatile("st.global.v4.f32 [%0], {%1, %2, %3, %4};" ::"l"(p), "f"(a), "f"(b), "f"(c), "f"(d) : "memory");
}
#endif

// Stores a lane's K outputs from t0 (16-byte stores when the row allows), guarded at L.
template <int K>
__device__ __forceinline__ void ck_store(float* base, int64_t stride, int64_t t0, int64_t L, bool vec,
                                         const float (&v)[K]) {
  static_assert(K % 4 == 0, "whole float4s");
  if (vec && t0 + K <= L) {
#pragma unroll
    for (int j = 0; j < K / 4; ++j) st_global_v4(base + t0 + 4 * j, v[4 * j], v[4 * j + 1], v[4 * j + 2], v[4 * j + 3]);
    return;
  }
#pragma unroll
  for (int k = 0; k < K; ++k)
    if (t0 + k < L) base[(t0 + k) * stride] = v[k];
}

}  // namespace mdqn::ops::cuda::detail
