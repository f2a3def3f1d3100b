// Backward of the fused CPU selective scan for one (batch, B/C group): the reverse recurrence over
// the N lanes, the gate's backward and the per-row partial sums that selective_scan_bwd reduces in a
// fixed order. Compiled once per instruction set, as selective_scan_cpu_kernel.h explains.
#pragma once
#ifndef MDQN_CPU_ISA_NS
#error "define MDQN_CPU_ISA_NS before including selective_scan_cpu_bwd_task.h"
#endif
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

#include "models/ops/selective_scan/selective_scan_cpu_fwd_task.h"  // scan_lanes_saving, use_row_kernels

namespace mdqn::ops::cpu::MDQN_CPU_ISA_NS {
namespace {

// Per-(batch, channel) partial sums of the gradients that are reduced over the batch afterwards.
// Not filled: each (batch, channel) row's task writes its entries before the reduction reads them
// (a population's dA partials are tens of MB, and a fill was a serial pass over them).
template <typename T>
struct Partials {
  std::unique_ptr<T[]> dA, dD, dbias;  // (Bsz, D, N), (Bsz, D), (Bsz, D)
};

// One reverse step over the N lanes: lam = a[t+1] lam + dy C (anext null at t = L-1), then the
// per-lane terms of du, ddt, dA, dB, dC. Returns sum lam B via s1 and sum lam A a h[t-1].
template <typename T>
inline void reverse_lanes(const T* __restrict anext, const T* __restrict Ad, const T* __restrict Bn,
                          const T* __restrict Cn, const T* __restrict at, const T* __restrict ht,
                          const T* __restrict hprev, T dt, T dtu, T dy, T* __restrict lam, T* __restrict t1,
                          T* __restrict t2, T* __restrict dAacc, T* __restrict dBn, T* __restrict dCn, int64_t N) {
  if (anext) {
    for (int64_t n = 0; n < N; ++n) lam[n] = anext[n] * lam[n] + dy * Cn[n];
  } else {
    for (int64_t n = 0; n < N; ++n) lam[n] = dy * Cn[n];
  }
  for (int64_t n = 0; n < N; ++n) {
    const T la = lam[n] * at[n] * hprev[n];
    t1[n] = lam[n] * Bn[n];
    t2[n] = Ad[n] * la;
    dAacc[n] += dt * la;
    dBn[n] += lam[n] * dtu;
    dCn[n] += dy * ht[n];
  }
}

// dy through the gate and dz for step t of a row. With last_only the steps before the last have no
// upstream gradient (dy = dz = 0); y_pre(t), the pre-gate output, is asked for only where dz needs it.
template <typename T, class PreGateY>
inline void gate_backward_step(const SelectiveScanBwdParams& p, const RowInputs<T>& r, const RowBuffers<T>& rb,
                               const T* dout, int64_t t, PreGateY&& y_pre, T* dz, int64_t dz_l, T* dys) {
  if (p.last_only && t + 1 < p.seqlen) {
    if (r.z) dz[t * dz_l] = T(0);
    dys[t] = T(0);
    return;
  }
  const T gt = dout[p.last_only ? 0 : t * p.dout_l_stride];
  if (r.z) {
    const T y = y_pre(t);
    const T zt = rb.z[t], sz = rb.sz[t];
    dz[t * dz_l] = gt * y * sz * (T(1) + zt * (T(1) - sz));
    dys[t] = gt * rb.gate[t];
  } else {
    dys[t] = gt;
  }
}

template <typename T>
void bwd_task(const SelectiveScanBwdParams& p, int64_t b, int64_t g, Partials<T>& part, std::vector<T>& scratch) {
  const int64_t L = p.seqlen, N = p.dstate, Dm = p.dim;
  // Tiles: B, C, dB, dC, decays a[t], states h[t] (each L x N), dy per step, then per-lane rows.
  const int64_t blk = row_block(L, p.dim_per_group);
  // Only the accumulated tiles (dB, dC) and the zero state need a fill; the rest is written first.
  scratch.resize(static_cast<size_t>(6 * L * N + 4 * L + 6 * N + kRowBuffers * blk * L));
  T* Bt = scratch.data();
  T* Ct = Bt + L * N;
  T* dBt = Ct + L * N;
  T* dCt = dBt + L * N;
  T* a = dCt + L * N;
  T* hs = a + L * N;
  T* dys = hs + L * N;
  T* Ad = dys + L;
  T* lam = Ad + N;
  T* zeros = lam + N;
  T* t1 = zeros + N;
  T* t2 = t1 + N;
  T* dAacc = t2 + N;
  T* ys = dAacc + N;  // per-step sums of the row kernels: y before D and the gate, s1, s2
  T* s1s = ys + L;
  T* s2s = s1s + L;
  const RowBuffers<T> rbs = carve_rows(s2s + L, blk * L);
  std::fill(dBt, dBt + 2 * L * N, T(0));  // dB and dC tiles
  std::fill(zeros, zeros + N, T(0));
  [[maybe_unused]] const bool rows_path = use_row_kernels<T>(N);
  pack_bc_tiles(p, b, g, L, N, Bt, Ct);
  // Group g's channel 0 in dout, du, ddelta, dz (channels are addressed per group, as in row_inputs).
  const T* dout_g = static_cast<const T*>(p.dout_ptr) + b * p.dout_batch_stride + g * p.dout_group_stride;
  T* du_g = static_cast<T*>(p.du_ptr) + b * p.du_batch_stride + g * p.du_group_stride;
  T* ddelta_g = static_cast<T*>(p.ddelta_ptr) + b * p.ddelta_batch_stride + g * p.ddelta_group_stride;
  T* dz_g = p.dz_ptr ? static_cast<T*>(p.dz_ptr) + b * p.dz_batch_stride + g * p.dz_group_stride : nullptr;
  const int64_t d0 = g * p.dim_per_group, d_end = d0 + p.dim_per_group;
  for (int64_t d = d0; d < d_end; ++d) {
    const RowBuffers<T> rb = block_row(p, b, g, d, L, blk, true, rbs);
    const RowInputs<T> r = row_inputs<T>(p, b, g, d);
    const T* dout = dout_g + (d - d0) * p.dout_d_stride;
    T* du = du_g + (d - d0) * p.du_d_stride;
    T* ddelta = ddelta_g + (d - d0) * p.ddelta_d_stride;
    T* dz = dz_g ? dz_g + (d - d0) * p.dz_d_stride : nullptr;
    const int64_t du_l = p.du_l_stride, ddelta_l = p.ddelta_l_stride, dz_l = p.dz_l_stride;
    const T* ypre = p.ypre_ptr ? static_cast<const T*>(p.ypre_ptr) + (b * Dm + d) * L : nullptr;
    load_A_row(p, d, Ad);
#if defined(MDQN_SCAN_HAVE_ROWS)
    if constexpr (std::is_same_v<T, float>) {
      if (rows_path) {
        rows::with_nv(N, [&](auto nv) {
          constexpr int NV = decltype(nv)::value;
          // dz needs the pre-gate y: the last step's is recomputed, a full scan's was saved (ypre).
          if (p.last_only)
            rows::scan_row<NV, true, rows::kLastOutput>(Ad, Bt, Ct, rb.dt, rb.u, L, a, hs, ys);
          else
            rows::scan_row<NV, true, rows::kNoOutput>(Ad, Bt, Ct, rb.dt, rb.u, L, a, hs, ys);
        });
        auto y_pre = [&](int64_t t) { return p.last_only ? ys[t] + r.D * rb.u[t] : ypre[t]; };
        for (int64_t t = 0; t < L; ++t) gate_backward_step(p, r, rb, dout, t, y_pre, dz, dz_l, dys);
        rows::with_nv(N, [&](auto nv) {
          float* dA_row = part.dA.get() + (b * Dm + d) * N;
          if (p.last_only)
            rows::bwd_reverse_row<decltype(nv)::value, true>(Ad, Bt, Ct, a, hs, rb.dt, rb.u, dys, L, dBt, dCt, s1s,
                                                             s2s, dA_row);
          else
            rows::bwd_reverse_row<decltype(nv)::value>(Ad, Bt, Ct, a, hs, rb.dt, rb.u, dys, L, dBt, dCt, s1s, s2s,
                                                       dA_row);
        });
        T dD = T(0), dbias = T(0);
        for (int64_t t = L - 1; t >= 0; --t) {
          const T ut = rb.u[t], dt = rb.dt[t], dy = dys[t];
          T ddt = s1s[t] * ut + s2s[t];
          du[t * du_l] = r.D * dy + dt * s1s[t];
          dD += dy * ut;
          if (p.delta_softplus) ddt *= rb.sraw[t];
          ddelta[t * ddelta_l] = ddt;
          dbias += ddt;
        }
        part.dD[b * Dm + d] = dD;
        part.dbias[b * Dm + d] = dbias;
        continue;
      }
    }
#endif
    // Pass 1, forward recompute: decays, states, and dy (through the gate, from the pre-gate y).
    for (int64_t t = 0; t < L; ++t) {
      const T dt = rb.dt[t];
      T* ht = hs + t * N;
      scan_lanes_saving(Ad, Bt + t * N, t > 0 ? ht - N : zeros, dt, dt * rb.u[t], a + t * N, ht, N);
      gate_backward_step(p, r, rb, dout, t, [&](int64_t s) {
        if (!p.last_only) return ypre[s];
        T* hc = t1;
        const T* Cn = Ct + s * N;
        for (int64_t n = 0; n < N; ++n) hc[n] = ht[n] * Cn[n];
        return lane_sum(hc, N) + r.D * rb.u[s];
      }, dz, dz_l, dys);
    }
    // Pass 2, reverse scan of the adjoint: lam[t] = dy[t] C[t] + a[t+1] lam[t+1].
    std::fill(dAacc, dAacc + N, T(0));
    T dD = T(0), dbias = T(0);
    for (int64_t t = L - 1; t >= 0; --t) {
      const T ut = rb.u[t], dt = rb.dt[t], dy = dys[t];
      reverse_lanes(t + 1 < L ? a + (t + 1) * N : nullptr, Ad, Bt + t * N, Ct + t * N, a + t * N, hs + t * N,
                    t > 0 ? hs + (t - 1) * N : zeros, dt, dt * ut, dy, lam, t1, t2, dAacc, dBt + t * N,
                    dCt + t * N, N);
      const T s1 = lane_sum(t1, N);
      T ddt = s1 * ut + lane_sum(t2, N);
      du[t * du_l] = r.D * dy + dt * s1;
      dD += dy * ut;
      if (p.delta_softplus) ddt *= rb.sraw[t];
      ddelta[t * ddelta_l] = ddt;
      dbias += ddt;
    }
    std::copy(dAacc, dAacc + N, part.dA.get() + (b * Dm + d) * N);
    part.dD[b * Dm + d] = dD;
    part.dbias[b * Dm + d] = dbias;
  }
  T* dB = static_cast<T*>(p.dB_ptr) + (b * p.ngroups + g) * N * L;
  T* dC = static_cast<T*>(p.dC_ptr) + (b * p.ngroups + g) * N * L;
  for (int64_t t = 0; t < L; ++t)
    for (int64_t n = 0; n < N; ++n) {
      dB[n * L + t] = dBt[t * N + n];
      dC[n * L + t] = dCt[t * N + n];
    }
}

}  // namespace
}  // namespace mdqn::ops::cpu::MDQN_CPU_ISA_NS
