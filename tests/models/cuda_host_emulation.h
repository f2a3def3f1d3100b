#pragma once
// Runs our CUDA kernels' source on the CPU, so that CI (no GPU) checks their indexing, tiling,
// shared-memory staging, boundary handling and arithmetic against the CPU op. Include it before any
// kernel header: it defines MDQN_CUDA_HOST_EMULATION (the kernel headers then skip cuda_runtime.h
// and their inline PTX, whose stand-ins are defined here) and the CUDA keywords as C++.
//
// A block runs as one host thread per CUDA thread; __syncthreads is a barrier of the block's
// threads, and warp shuffles and __syncwarp rendezvous the 32 threads of a warp. `__shared__`
// becomes `static`, so blocks run one at a time. What it cannot show: memory ordering (cp.async
// copies complete at once here, so a missing wait would go unseen), timing, occupancy, register
// limits, and the hardware's approximate exp2 (std::exp2 stands in; the tests' tolerances cover it).
#define MDQN_CUDA_HOST_EMULATION 1

#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <type_traits>
#include <vector>

#define __host__
#define __device__
#define __global__
#define __forceinline__ inline
#define __launch_bounds__(...)
#define __shared__ static
#define __align__(n) __attribute__((aligned(n)))

struct alignas(8) float2 {
  float x, y;
};
struct alignas(16) float4 {
  float x, y, z, w;
};
inline float2 make_float2(float x, float y) { return {x, y}; }
inline float4 make_float4(float x, float y, float z, float w) { return {x, y, z, w}; }
struct uint3 {
  unsigned x = 0, y = 0, z = 0;
};
struct dim3 {
  unsigned x, y, z;
  dim3(unsigned x_ = 1, unsigned y_ = 1, unsigned z_ = 1) : x(x_), y(y_), z(z_) {}
};

namespace mdqn::testing::cuda_emu {

// A reusable barrier of n threads (generation counted, so a fast thread cannot lap a slow one).
class Barrier {
 public:
  explicit Barrier(int n) : n_(n) {}
  void wait() {
    std::unique_lock<std::mutex> lock(mu_);
    const uint64_t gen = gen_;
    if (++arrived_ == n_) {
      arrived_ = 0;
      ++gen_;
      cv_.notify_all();
    } else {
      cv_.wait(lock, [&] { return gen_ != gen; });
    }
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  int n_, arrived_ = 0;
  uint64_t gen_ = 0;
};

struct Warp {
  Barrier barrier{32};
  float slot[32] = {};
};

struct ThreadContext {
  uint3 thread_idx, block_idx, block_dim, grid_dim;
  Barrier* block = nullptr;
  Warp* warp = nullptr;
};
inline thread_local ThreadContext ctx;

// Exchanges v across the calling thread's warp and returns lane src's value.
inline float warp_exchange(float v, int src) {
  Warp& w = *ctx.warp;
  const int lane = static_cast<int>(ctx.thread_idx.x % 32);
  w.slot[lane] = v;
  w.barrier.wait();
  const float r = w.slot[src];
  w.barrier.wait();  // nobody overwrites a slot before every lane has read
  return r;
}

// Runs kernel() for every block of grid (x, y) with `threads` threads (a multiple of 32): the same
// host threads run the blocks one after another, meeting at a barrier between blocks (their
// `__shared__` statics must not be restaged while a thread of the previous block still reads them).
template <class Kernel>
void launch(unsigned grid_x, unsigned grid_y, int threads, Kernel&& kernel) {
  Barrier block(threads);
  std::vector<Warp> warps(static_cast<size_t>((threads + 31) / 32));
  std::vector<std::thread> pool;
  pool.reserve(static_cast<size_t>(threads));
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      ctx.thread_idx = {static_cast<unsigned>(t), 0, 0};
      ctx.block_dim = {static_cast<unsigned>(threads), 1, 1};
      ctx.grid_dim = {grid_x, grid_y, 1};
      ctx.block = &block;
      ctx.warp = &warps[static_cast<size_t>(t / 32)];
      for (unsigned by = 0; by < grid_y; ++by)
        for (unsigned bx = 0; bx < grid_x; ++bx) {
          ctx.block_idx = {bx, by, 0};
          kernel();
          block.wait();
        }
    });
  for (auto& th : pool) th.join();
}

// The launchers' Launch policy (selective_scan_{fwd,bwd}_launch.cuh) that runs each kernel here, so
// the tests go through the launchers' own instance, grid and vector-mask choices.
// As StreamLaunch, Params come from the kernel alone.
struct HostLaunch {
  template <class... Params>
  void operator()(const char*, void (*kernel)(Params...), dim3 grid, unsigned threads,
                  std::decay_t<Params>... args) const {
    if (grid.z != 1) throw std::logic_error("cuda_emu::HostLaunch: grids are 2-D here");
    launch(grid.x, grid.y, static_cast<int>(threads), [&] { kernel(args...); });
  }
};

}  // namespace mdqn::testing::cuda_emu

#define threadIdx (::mdqn::testing::cuda_emu::ctx.thread_idx)
#define blockIdx (::mdqn::testing::cuda_emu::ctx.block_idx)
#define blockDim (::mdqn::testing::cuda_emu::ctx.block_dim)
#define gridDim (::mdqn::testing::cuda_emu::ctx.grid_dim)

inline void __syncthreads() { mdqn::testing::cuda_emu::ctx.block->wait(); }
inline void __syncwarp(unsigned = 0xffffffffu) { mdqn::testing::cuda_emu::ctx.warp->barrier.wait(); }
inline float __shfl_xor_sync(unsigned, float v, int mask) {
  return mdqn::testing::cuda_emu::warp_exchange(v, static_cast<int>(threadIdx.x % 32) ^ mask);
}
inline float __shfl_up_sync(unsigned, float v, unsigned delta, int width = 32) {
  const int lane = static_cast<int>(threadIdx.x % 32), in_seg = lane % width;
  return mdqn::testing::cuda_emu::warp_exchange(
      v, in_seg >= static_cast<int>(delta) ? lane - static_cast<int>(delta) : lane);
}
inline float __expf(float x) { return std::exp(x); }
inline float __logf(float x) { return std::log(x); }
inline float __fdividef(float a, float b) { return a / b; }

// Stand-ins for the kernels' inline PTX (selective_scan_chunked_util.cuh, selective_scan_kernel.cuh).
namespace mdqn::ops::cuda::detail {
inline float ex2_approx(float x) { return std::exp2(x); }
inline float lg2_approx(float x) { return std::log2(x); }
inline float rcp_approx(float x) { return 1.f / x; }
inline void st_global_v4(float* p, float a, float b, float c, float d) { p[0] = a, p[1] = b, p[2] = c, p[3] = d; }
inline void cp_async16(float* smem, const float* gmem) { std::memcpy(smem, gmem, 16); }
inline void cp_async_commit() {}
inline void cp_async_wait_prev() {}
inline void prefetch_l2(const float*) {}
}  // namespace mdqn::ops::cuda::detail
