// Per-row inputs of the fused CPU scan (selective_scan_cpu_kernel.h), compiled once per ISA inside
// its namespace: B/C tiles, one row's strided inputs, and a block of rows' time-step inputs made
// contiguous with their per-step transcendentals done as long vector loops.
#pragma once
#ifndef MDQN_CPU_ISA_NS
#error "define MDQN_CPU_ISA_NS before including selective_scan_cpu_inputs.h"
#endif
#include <algorithm>
#include <cstdint>

#include "models/ops/selective_scan/selective_scan_cpu_math.h"
#include "models/ops/selective_scan/selective_scan_params.h"

namespace mdqn::ops::cpu::MDQN_CPU_ISA_NS {
namespace {

// Copies B or C of one (batch, group) into a contiguous (L, N) tile: the lanes of one time step
// become unit-stride, and the tile is reused by every channel of the group.
template <typename T>
void pack_tile(const T* src, int64_t n_stride, int64_t l_stride, int64_t L, int64_t N, T* dst) {
  for (int64_t t = 0; t < L; ++t)
    for (int64_t n = 0; n < N; ++n) dst[t * N + n] = src[n * n_stride + t * l_stride];
}

// B and C of batch b, group g into their (L, N) tiles Bt and Ct.
template <typename T>
void pack_bc_tiles(const SelectiveScanParams& p, int64_t b, int64_t g, int64_t L, int64_t N, T* Bt, T* Ct) {
  pack_tile(static_cast<const T*>(p.B_ptr) + b * p.B_batch_stride + g * p.B_group_stride, p.B_n_stride,
            p.B_l_stride, L, N, Bt);
  pack_tile(static_cast<const T*>(p.C_ptr) + b * p.C_batch_stride + g * p.C_group_stride, p.C_n_stride,
            p.C_l_stride, L, N, Ct);
}

template <typename T>
struct RowInputs {
  const T* u;
  const T* delta;
  const T* z;
  int64_t u_l, delta_l, z_l;
  T D, bias;
};

// Row (b, d) of u, delta, z, d being in group g: channels are addressed per group
// (SelectiveScanParams), so a population's members may lie anywhere in memory. The caller passes g
// (the tasks run per group), which saves a division per row.
template <typename T>
RowInputs<T> row_inputs(const SelectiveScanParams& p, int64_t b, int64_t g, int64_t d) {
  const int64_t i = d - g * p.dim_per_group;
  RowInputs<T> r;
  r.u = static_cast<const T*>(p.u_ptr) + b * p.u_batch_stride + g * p.u_group_stride + i * p.u_d_stride;
  r.delta =
      static_cast<const T*>(p.delta_ptr) + b * p.delta_batch_stride + g * p.delta_group_stride + i * p.delta_d_stride;
  r.z = p.z_ptr ? static_cast<const T*>(p.z_ptr) + b * p.z_batch_stride + g * p.z_group_stride + i * p.z_d_stride
                : nullptr;
  r.u_l = p.u_l_stride;
  r.delta_l = p.delta_l_stride;
  r.z_l = p.z_l_stride;
  r.D = p.D_ptr ? static_cast<const T*>(p.D_ptr)[d * p.D_stride] : T(0);
  r.bias = p.delta_bias_ptr ? static_cast<const T*>(p.delta_bias_ptr)[d * p.delta_bias_stride] : T(0);
  return r;
}

template <typename T>
void load_A_row(const SelectiveScanParams& p, int64_t d, T* Ad) {
  const T* A = static_cast<const T*>(p.A_ptr) + d * p.A_d_stride;
  for (int64_t n = 0; n < p.dstate; ++n) Ad[n] = A[n * p.A_n_stride];
}

// A block of rows' time-step inputs made contiguous ((rows, L) each), with the per-step
// transcendentals done as long vector loops over rows x L: raw = delta + bias, dt = softplus(raw)
// or raw, sz = sigmoid(z), gate = z * sz (last step only with last_only), sraw = sigmoid(raw)
// (backward only). Blocking rows keeps these loops long when L is short (L = 8 in RL), where
// per-row loops were mostly overhead.
template <typename T>
struct RowBuffers {
  T *u, *raw, *dt, *z, *sz, *gate, *sraw;
  RowBuffers row(int64_t i, int64_t L) const {
    const int64_t o = i * L;
    return {u + o, raw + o, dt + o, z + o, sz + o, gate + o, sraw + o};
  }
};
constexpr int64_t kRowBuffers = 7;
constexpr int64_t kRowBlockElems = 4096;

inline int64_t row_block(int64_t L, int64_t rows) {
  return std::max<int64_t>(1, std::min(rows, kRowBlockElems / std::max<int64_t>(L, 1)));
}

template <typename T>
RowBuffers<T> carve_rows(T* base, int64_t n) {
  return {base, base + n, base + 2 * n, base + 3 * n, base + 4 * n, base + 5 * n, base + 6 * n};
}

template <typename T>
void prepare_rows(const SelectiveScanParams& p, int64_t b, int64_t g, int64_t d0, int64_t rows, int64_t L,
                  bool backward, const RowBuffers<T>& rb) {
  const int64_t n = rows * L;
  for (int64_t i = 0; i < rows; ++i) {
    const RowInputs<T> r = row_inputs<T>(p, b, g, d0 + i);
    T* __restrict u = rb.u + i * L;
    T* __restrict raw = rb.raw + i * L;
    for (int64_t t = 0; t < L; ++t) {
      u[t] = r.u[t * r.u_l];
      raw[t] = r.delta[t * r.delta_l] + r.bias;
    }
    if (r.z) {
      T* __restrict z = rb.z + i * L;
      // With last_only only the last step is gated; the other steps' z entries stay unused.
      for (int64_t t = p.last_only ? L - 1 : 0; t < L; ++t) z[t] = r.z[t * r.z_l];
    }
  }
  const T* __restrict raw = rb.raw;
  T* __restrict dt = rb.dt;
  if (p.delta_softplus && backward) {
    T* __restrict sraw = rb.sraw;
    for (int64_t k = 0; k < n; ++k) softplus_sigmoid_lane(raw[k], dt[k], sraw[k]);
  } else if (p.delta_softplus) {
    for (int64_t k = 0; k < n; ++k) dt[k] = softplus_lane(raw[k]);
  } else {
    std::copy(raw, raw + n, dt);
  }
  if (p.z_ptr && p.last_only) {
    for (int64_t k = L - 1; k < n; k += L) {
      rb.sz[k] = sigmoid_lane(rb.z[k]);
      rb.gate[k] = rb.z[k] * rb.sz[k];
    }
  } else if (p.z_ptr) {
    const T* __restrict z = rb.z;
    T* __restrict sz = rb.sz;
    T* __restrict gate = rb.gate;
    for (int64_t k = 0; k < n; ++k) sz[k] = sigmoid_lane(z[k]);
    for (int64_t k = 0; k < n; ++k) gate[k] = z[k] * sz[k];
  }
}

// Channel d's row of the block buffers rbs, which hold blk channels of group g; the block is
// prepared at its first channel. The channel loop of fwd_task and bwd_task.
template <typename T>
RowBuffers<T> block_row(const SelectiveScanParams& p, int64_t b, int64_t g, int64_t d, int64_t L, int64_t blk,
                        bool backward, const RowBuffers<T>& rbs) {
  const int64_t d0 = g * p.dim_per_group, i = (d - d0) % blk;
  if (i == 0) prepare_rows(p, b, g, d, std::min(blk, d0 + p.dim_per_group - d), L, backward, rbs);
  return rbs.row(i, L);
}

}  // namespace
}  // namespace mdqn::ops::cpu::MDQN_CPU_ISA_NS
