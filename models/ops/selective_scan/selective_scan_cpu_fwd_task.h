// Forward of the fused CPU selective scan for one (batch, B/C group): the generic N-lane recurrence
// and the choice of the register-resident row kernels. Compiled once per instruction set, inside the
// per-ISA namespace (internal linkage), as selective_scan_cpu_kernel.h explains.
#pragma once
#ifndef MDQN_CPU_ISA_NS
#error "define MDQN_CPU_ISA_NS before including selective_scan_cpu_fwd_task.h"
#endif
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "models/ops/selective_scan/selective_scan_cpu.h"
#include "models/ops/selective_scan/selective_scan_cpu_inputs.h"
#include "models/ops/selective_scan/selective_scan_cpu_math.h"
#include "models/ops/selective_scan/selective_scan_cpu_rows.h"
#include "models/ops/selective_scan/selective_scan_params.h"

namespace mdqn::ops::cpu::MDQN_CPU_ISA_NS {
namespace {

// The register-resident row kernels (selective_scan_cpu_rows.h) take float32 rows with N = 8..64
// in steps of 8; every other case runs the generic N-lane loops below (set_row_kernels(false): every
// case, for tests that compare the two).
template <typename T>
bool use_row_kernels(int64_t N) {
#if defined(MDQN_SCAN_HAVE_ROWS)
  return row_kernels_enabled() && std::is_same_v<T, float> && N % 8 == 0 && N >= 8 && N <= 64;
#else
  (void)N;
  return false;
#endif
}

// h = exp(dt A) h + dt u B; hc = h C. scan_lanes_saving (the backward's recompute) keeps the decay
// at[n] and the state ht[n] of the step instead of hc.
template <typename T>
inline void scan_lanes(const T* __restrict Ad, const T* __restrict Bn, const T* __restrict Cn, T dt, T dtu,
                       T* __restrict h, T* __restrict hc, int64_t N) {
  for (int64_t n = 0; n < N; ++n) {
    h[n] = exp_lane(dt * Ad[n]) * h[n] + dtu * Bn[n];
    hc[n] = h[n] * Cn[n];
  }
}
template <typename T>
inline void scan_lanes_saving(const T* __restrict Ad, const T* __restrict Bn, const T* __restrict hprev, T dt,
                              T dtu, T* __restrict at, T* __restrict ht, int64_t N) {
  for (int64_t n = 0; n < N; ++n) {
    at[n] = exp_lane(dt * Ad[n]);
    ht[n] = at[n] * hprev[n] + dtu * Bn[n];
  }
}

template <typename T>
void fwd_task(const SelectiveScanParams& p, int64_t b, int64_t g, std::vector<T>& scratch) {
  const int64_t L = p.seqlen, N = p.dstate;
  const int64_t blk = row_block(L, p.dim_per_group);
  // Every scratch value is written before it is read, so a reused buffer needs no zero fill.
  scratch.resize(static_cast<size_t>(2 * L * N + 3 * N + L + kRowBuffers * blk * L));
  T* Bt = scratch.data();
  T* Ct = Bt + L * N;
  T* Ad = Ct + L * N;
  T* h = Ad + N;
  T* hc = h + N;
  T* ys = hc + N;
  const RowBuffers<T> rbs = carve_rows(ys + L, blk * L);
  [[maybe_unused]] const bool rows_path = use_row_kernels<T>(N);
  pack_bc_tiles(p, b, g, L, N, Bt, Ct);
  const int64_t d0 = g * p.dim_per_group, d_end = d0 + p.dim_per_group;
  T* const out_g = static_cast<T*>(p.out_ptr) + b * p.out_batch_stride + g * p.out_group_stride;
  for (int64_t d = d0; d < d_end; ++d) {
    const RowBuffers<T> rb = block_row(p, b, g, d, L, blk, false, rbs);
    const RowInputs<T> r = row_inputs<T>(p, b, g, d);
    T* out = out_g + (d - d0) * p.out_d_stride;
    T* ypre = p.ypre_ptr ? static_cast<T*>(p.ypre_ptr) + (b * p.dim + d) * L : nullptr;
    load_A_row(p, d, Ad);
#if defined(MDQN_SCAN_HAVE_ROWS)
    if constexpr (std::is_same_v<T, float>) {
      if (rows_path) {
        rows::with_nv(N, [&](auto nv) {
          if (p.last_only)
            rows::scan_row<decltype(nv)::value, false, rows::kLastOutput>(Ad, Bt, Ct, rb.dt, rb.u, L, nullptr, nullptr,
                                                                          ys);
          else
            rows::scan_row<decltype(nv)::value, false>(Ad, Bt, Ct, rb.dt, rb.u, L, nullptr, nullptr, ys);
        });
        for (int64_t t = p.last_only ? L - 1 : 0; t < L; ++t) {
          T y = ys[t] + r.D * rb.u[t];
          if (ypre) ypre[t] = y;
          if (r.z) y *= rb.gate[t];
          out[p.last_only ? 0 : t * p.out_l_stride] = y;
        }
        continue;
      }
    }
#endif
    std::fill(h, h + N, T(0));
    for (int64_t t = 0; t < L; ++t) {
      scan_lanes(Ad, Bt + t * N, Ct + t * N, rb.dt[t], rb.dt[t] * rb.u[t], h, hc, N);
      if (p.last_only && t + 1 < L) continue;
      T y = lane_sum(hc, N) + r.D * rb.u[t];
      if (ypre) ypre[t] = y;
      if (r.z) y *= rb.gate[t];
      out[p.last_only ? 0 : t * p.out_l_stride] = y;
    }
  }
}

}  // namespace
}  // namespace mdqn::ops::cpu::MDQN_CPU_ISA_NS
