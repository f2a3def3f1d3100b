// Fused CPU forward and hand-written backward of the selective scan (spec §3.2, §4.1, §4.3).
// Legend: u, delta, z, out (Bsz, D, L); A (D, N); B, C (Bsz, G, N, L); D, delta_bias (D).
#include "models/ops/selective_scan/selective_scan_cpu.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <vector>

namespace mdqn::ops::cpu {
namespace {

// Cephes-style expf: range reduction to [-ln2/2, ln2/2] and a degree-6 polynomial, written without
// library calls or branches so the N-lane loops vectorise (std::exp would not). About 2 ulp.
inline float exp_lane(float x) {
  const float xc = std::min(std::max(x, -87.0f), 88.0f);
  const float t = xc * 1.44269504088896341f + 0.5f;
  float fi = static_cast<float>(static_cast<int32_t>(t));
  fi -= static_cast<float>(fi > t);  // truncation -> floor, as arithmetic so GCC if-converts it
  float r = xc - fi * 0.693359375f;
  r = r + fi * 2.12194440e-4f;
  float poly = 1.9875691500e-4f;
  poly = poly * r + 1.3981999507e-3f;
  poly = poly * r + 8.3334519073e-3f;
  poly = poly * r + 4.1665795894e-2f;
  poly = poly * r + 1.6666665459e-1f;
  poly = poly * r + 5.0000001201e-1f;
  poly = poly * (r * r) + r + 1.0f;
  const int32_t bits = (static_cast<int32_t>(fi) + 127) << 23;
  float scale;
  std::memcpy(&scale, &bits, sizeof(scale));
  return poly * scale * static_cast<float>(x >= -87.0f);  // exact 0 below the float range
}
// Double is the gradcheck path: accuracy over speed.
inline double exp_lane(double x) { return std::exp(x); }

template <typename T>
inline T softplus_thresholded(T x) {
  return x <= T(20) ? std::log1p(std::exp(x)) : x;
}
template <typename T>
inline T sigmoid(T x) {
  return T(1) / (T(1) + std::exp(-x));
}

// Eight independent partial sums: vectorises without -ffast-math, and the fixed order keeps the
// result bit-reproducible run to run.
template <typename T>
inline T lane_sum(const T* x, int64_t n) {
  T acc[8] = {T(0), T(0), T(0), T(0), T(0), T(0), T(0), T(0)};
  int64_t i = 0;
  for (; i + 8 <= n; i += 8)
    for (int j = 0; j < 8; ++j) acc[j] += x[i + j];
  for (int j = 0; i < n; ++i, ++j) acc[j] += x[i];
  return ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7]));
}

// Copies B or C of one (batch, group) into a contiguous (L, N) tile: the lanes of one time step
// become unit-stride, and the tile is reused by every channel of the group.
template <typename T>
void pack_tile(const T* src, int64_t n_stride, int64_t l_stride, int64_t L, int64_t N, T* dst) {
  for (int64_t t = 0; t < L; ++t)
    for (int64_t n = 0; n < N; ++n) dst[t * N + n] = src[n * n_stride + t * l_stride];
}

template <typename T>
struct RowInputs {
  const T* u;
  const T* delta;
  const T* z;
  int64_t u_l, delta_l, z_l;
  T D, bias;
};

template <typename T>
RowInputs<T> row_inputs(const SelectiveScanParams& p, int64_t b, int64_t d) {
  RowInputs<T> r;
  r.u = static_cast<const T*>(p.u_ptr) + b * p.u_batch_stride + d * p.u_d_stride;
  r.delta = static_cast<const T*>(p.delta_ptr) + b * p.delta_batch_stride + d * p.delta_d_stride;
  r.z = p.z_ptr ? static_cast<const T*>(p.z_ptr) + b * p.z_batch_stride + d * p.z_d_stride : nullptr;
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

template <typename T>
void fwd_task(const SelectiveScanParams& p, int64_t b, int64_t g, std::vector<T>& scratch) {
  const int64_t L = p.seqlen, N = p.dstate;
  scratch.assign(static_cast<size_t>(2 * L * N + 3 * N), T(0));
  T* Bt = scratch.data();
  T* Ct = Bt + L * N;
  T* Ad = Ct + L * N;
  T* h = Ad + N;
  T* hc = h + N;
  pack_tile(static_cast<const T*>(p.B_ptr) + b * p.B_batch_stride + g * p.B_group_stride, p.B_n_stride,
            p.B_l_stride, L, N, Bt);
  pack_tile(static_cast<const T*>(p.C_ptr) + b * p.C_batch_stride + g * p.C_group_stride, p.C_n_stride,
            p.C_l_stride, L, N, Ct);
  for (int64_t d = g * p.dim_per_group; d < (g + 1) * p.dim_per_group; ++d) {
    const RowInputs<T> r = row_inputs<T>(p, b, d);
    T* out = static_cast<T*>(p.out_ptr) + b * p.out_batch_stride + d * p.out_d_stride;
    load_A_row(p, d, Ad);
    std::fill(h, h + N, T(0));
    for (int64_t t = 0; t < L; ++t) {
      const T ut = r.u[t * r.u_l];
      T dt = r.delta[t * r.delta_l] + r.bias;
      if (p.delta_softplus) dt = softplus_thresholded(dt);
      const T dtu = dt * ut;
      const T* Bn = Bt + t * N;
      const T* Cn = Ct + t * N;
      for (int64_t n = 0; n < N; ++n) {
        h[n] = exp_lane(dt * Ad[n]) * h[n] + dtu * Bn[n];
        hc[n] = h[n] * Cn[n];
      }
      T y = lane_sum(hc, N) + r.D * ut;
      if (r.z) {
        const T zt = r.z[t * r.z_l];
        y *= zt * sigmoid(zt);
      }
      out[t * p.out_l_stride] = y;
    }
  }
}

// Per-(batch, channel) partial sums of the gradients that are reduced over the batch afterwards.
template <typename T>
struct Partials {
  std::vector<T> dA, dD, dbias;  // (Bsz, D, N), (Bsz, D), (Bsz, D)
};

template <typename T>
void bwd_task(const SelectiveScanBwdParams& p, int64_t b, int64_t g, Partials<T>& part, std::vector<T>& scratch) {
  const int64_t L = p.seqlen, N = p.dstate, Dm = p.dim;
  // Tiles: B, C, dB, dC, decays a[t], states h[t] (each L x N), then per-step and per-lane rows.
  scratch.assign(static_cast<size_t>(6 * L * N + 2 * L + 7 * N), T(0));
  T* Bt = scratch.data();
  T* Ct = Bt + L * N;
  T* dBt = Ct + L * N;
  T* dCt = dBt + L * N;
  T* a = dCt + L * N;
  T* hs = a + L * N;
  T* dts = hs + L * N;
  T* dys = dts + L;
  T* Ad = dys + L;
  T* lam = Ad + N;
  T* zeros = lam + N;
  T* t1 = zeros + N;
  T* t2 = t1 + N;
  T* dAacc = t2 + N;
  T* hc = dAacc + N;
  pack_tile(static_cast<const T*>(p.B_ptr) + b * p.B_batch_stride + g * p.B_group_stride, p.B_n_stride,
            p.B_l_stride, L, N, Bt);
  pack_tile(static_cast<const T*>(p.C_ptr) + b * p.C_batch_stride + g * p.C_group_stride, p.C_n_stride,
            p.C_l_stride, L, N, Ct);
  const T* dout_b = static_cast<const T*>(p.dout_ptr) + b * p.dout_batch_stride;
  for (int64_t d = g * p.dim_per_group; d < (g + 1) * p.dim_per_group; ++d) {
    const RowInputs<T> r = row_inputs<T>(p, b, d);
    const T* dout = dout_b + d * p.dout_d_stride;
    const int64_t row = (b * Dm + d) * L;
    T* du = static_cast<T*>(p.du_ptr) + row;
    T* ddelta = static_cast<T*>(p.ddelta_ptr) + row;
    T* dz = p.dz_ptr ? static_cast<T*>(p.dz_ptr) + row : nullptr;
    load_A_row(p, d, Ad);
    // Pass 1, forward recompute: decays, states, and dy (through the gate, from the pre-gate y).
    std::fill(lam, lam + N, T(0));  // used as h here
    for (int64_t t = 0; t < L; ++t) {
      const T ut = r.u[t * r.u_l];
      T dt = r.delta[t * r.delta_l] + r.bias;
      if (p.delta_softplus) dt = softplus_thresholded(dt);
      dts[t] = dt;
      const T dtu = dt * ut;
      const T* Bn = Bt + t * N;
      const T* Cn = Ct + t * N;
      T* at = a + t * N;
      T* ht = hs + t * N;
      for (int64_t n = 0; n < N; ++n) {
        at[n] = exp_lane(dt * Ad[n]);
        lam[n] = at[n] * lam[n] + dtu * Bn[n];
        ht[n] = lam[n];
        hc[n] = lam[n] * Cn[n];
      }
      const T gt = dout[t * p.dout_l_stride];
      if (r.z) {
        const T y = lane_sum(hc, N) + r.D * ut;
        const T zt = r.z[t * r.z_l];
        const T sz = sigmoid(zt);
        dz[t] = gt * y * sz * (T(1) + zt * (T(1) - sz));
        dys[t] = gt * zt * sz;
      } else {
        dys[t] = gt;
      }
    }
    // Pass 2, reverse scan of the adjoint: lam[t] = dy[t] C[t] + a[t+1] lam[t+1].
    std::fill(lam, lam + N, T(0));
    std::fill(dAacc, dAacc + N, T(0));
    T dD = T(0), dbias = T(0);
    for (int64_t t = L - 1; t >= 0; --t) {
      const T ut = r.u[t * r.u_l];
      const T dt = dts[t];
      const T dy = dys[t];
      const T* Bn = Bt + t * N;
      const T* Cn = Ct + t * N;
      const T* at = a + t * N;
      const T* ht = hs + t * N;
      const T* hprev = t > 0 ? hs + (t - 1) * N : zeros;
      if (t + 1 < L) {
        const T* anext = a + (t + 1) * N;
        for (int64_t n = 0; n < N; ++n) lam[n] = anext[n] * lam[n] + dy * Cn[n];
      } else {
        for (int64_t n = 0; n < N; ++n) lam[n] = dy * Cn[n];
      }
      const T dtu = dt * ut;
      T* dBn = dBt + t * N;
      T* dCn = dCt + t * N;
      for (int64_t n = 0; n < N; ++n) {
        const T la = lam[n] * at[n] * hprev[n];
        t1[n] = lam[n] * Bn[n];
        t2[n] = Ad[n] * la;
        dAacc[n] += dt * la;
        dBn[n] += lam[n] * dtu;
        dCn[n] += dy * ht[n];
      }
      const T s1 = lane_sum(t1, N);
      T ddt = s1 * ut + lane_sum(t2, N);
      du[t] = r.D * dy + dt * s1;
      dD += dy * ut;
      if (p.delta_softplus) {
        const T raw = r.delta[t * r.delta_l] + r.bias;
        if (raw <= T(20)) ddt *= sigmoid(raw);
      }
      ddelta[t] = ddt;
      dbias += ddt;
    }
    std::copy(dAacc, dAacc + N, part.dA.data() + (b * Dm + d) * N);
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

template <typename T>
void selective_scan_fwd(const SelectiveScanParams& p) {
  at::parallel_for(0, p.batch * p.ngroups, 1, [&](int64_t begin, int64_t end) {
    std::vector<T> scratch;
    for (int64_t i = begin; i < end; ++i) fwd_task<T>(p, i / p.ngroups, i % p.ngroups, scratch);
  });
}

template <typename T>
void selective_scan_bwd(const SelectiveScanBwdParams& p) {
  const int64_t Bsz = p.batch, Dm = p.dim, N = p.dstate;
  Partials<T> part;
  part.dA.assign(static_cast<size_t>(Bsz * Dm * N), T(0));
  part.dD.assign(static_cast<size_t>(Bsz * Dm), T(0));
  part.dbias.assign(static_cast<size_t>(Bsz * Dm), T(0));
  at::parallel_for(0, Bsz * p.ngroups, 1, [&](int64_t begin, int64_t end) {
    std::vector<T> scratch;
    for (int64_t i = begin; i < end; ++i) bwd_task<T>(p, i / p.ngroups, i % p.ngroups, part, scratch);
  });
  // Fixed-order reduction over the batch: the same inputs give bit-identical gradients.
  T* dA = static_cast<T*>(p.dA_ptr);
  std::fill(dA, dA + Dm * N, T(0));
  for (int64_t b = 0; b < Bsz; ++b)
    for (int64_t i = 0; i < Dm * N; ++i) dA[i] += part.dA[b * Dm * N + i];
  if (p.dD_ptr) {
    T* dD = static_cast<T*>(p.dD_ptr);
    std::fill(dD, dD + Dm, T(0));
    for (int64_t b = 0; b < Bsz; ++b)
      for (int64_t d = 0; d < Dm; ++d) dD[d] += part.dD[b * Dm + d];
  }
  if (p.ddelta_bias_ptr) {
    T* db = static_cast<T*>(p.ddelta_bias_ptr);
    std::fill(db, db + Dm, T(0));
    for (int64_t b = 0; b < Bsz; ++b)
      for (int64_t d = 0; d < Dm; ++d) db[d] += part.dbias[b * Dm + d];
  }
}

template void selective_scan_fwd<float>(const SelectiveScanParams&);
template void selective_scan_fwd<double>(const SelectiveScanParams&);
template void selective_scan_bwd<float>(const SelectiveScanBwdParams&);
template void selective_scan_bwd<double>(const SelectiveScanBwdParams&);

}  // namespace mdqn::ops::cpu
