#pragma once
// Selective-scan backward kernels, float32 (spec §4.1 formulas, §4.4 chunked recompute). A
// checkpoint pass (scan_fwd_kernel<..., true>) has stored the state entering every KT-step chunk;
// the gradient pass walks chunks last to first, rebuilds the chunk's states in registers from its
// checkpoint and runs the adjoint recurrence lambda_t = dy_t C_t + a_{t+1} lambda_{t+1} backwards.
// One block holds P * kRows channels of one (batch, group); dB/dC are summed over them in shared
// memory in a fixed order, then over blocks by reduce_tiles_kernel; dA/dD/ddelta_bias are per-row
// partials summed over the batch by reduce_batch_kernel. No atomics: repeated calls give equal bits.
#include "models/ops/selective_scan/selective_scan_kernel.cuh"

namespace mdqn::ops::cuda::detail {

template <int W, int S>
__global__ void __launch_bounds__(kScanThreads)
    scan_bwd_kernel(const SelectiveScanBwdParams p, int vec, int64_t n_chunks, int64_t tiles, ScanBwdWorkspace ws) {
  constexpr int KT = chunk_for(S), P = passes_for(S);
  constexpr int kRows = kScanThreads / W, kNS = W * S, kKP = KT >= 4 ? KT + 1 : KT;  // +1: no bank conflicts
  __shared__ float red[2][kRows][kNS][kKP];
  const int lane = threadIdx.x % W, rib = threadIdx.x / W;
  const int64_t b = blockIdx.y, grp = blockIdx.x / tiles, tile = blockIdx.x % tiles;
  const int64_t L = p.seqlen, N = p.dstate;
  const float* Bg = fptr(p.B_ptr) + b * p.B_batch_stride + grp * p.B_group_stride;
  const float* Cg = fptr(p.C_ptr) + b * p.C_batch_stride + grp * p.C_group_stride;
  const float* Brow[S];
  const float* Crow[S];
  float nmask[S];
#pragma unroll
  for (int s = 0; s < S; ++s) {
    const int n = lane + s * W;
    nmask[s] = n < N ? 1.f : 0.f;
    Brow[s] = Bg + (n < N ? n : 0) * p.B_n_stride;
    Crow[s] = Cg + (n < N ? n : 0) * p.C_n_stride;
  }
  int64_t d[P];
  bool row_ok[P];
  float A[P][S], A2[P][S], Dd[P], bias[P];
  float lam[P][S], anext[P][S], dA_acc[P][S], dD_acc[P], ddb_acc[P];
#pragma unroll
  for (int r = 0; r < P; ++r) {
    const int64_t j = (tile * P + r) * kRows + rib;
    row_ok[r] = j < p.dim_per_group;
    d[r] = grp * p.dim_per_group + (row_ok[r] ? j : 0);
    Dd[r] = p.D_ptr ? fptr(p.D_ptr)[d[r] * p.D_stride] : 0.f;
    bias[r] = p.delta_bias_ptr ? fptr(p.delta_bias_ptr)[d[r] * p.delta_bias_stride] : 0.f;
    dD_acc[r] = 0.f, ddb_acc[r] = 0.f;
#pragma unroll
    for (int s = 0; s < S; ++s) {
      const int n = lane + s * W;
      A[r][s] = n < N ? fptr(p.A_ptr)[d[r] * p.A_d_stride + n * p.A_n_stride] : 0.f;
      A2[r][s] = A[r][s] * kLog2e;  // as in the forward, so the recomputed states match its bits
      lam[r][s] = 0.f, anext[r][s] = 1.f, dA_acc[r][s] = 0.f;
    }
  }

  for (int64_t c = n_chunks - 1; c >= 0; --c) {
    const int64_t t0 = c * KT;
    float Bv[S][KT], Cv[S][KT];
#pragma unroll
    for (int s = 0; s < S; ++s) {
      load_seq<KT>(Brow[s], p.B_l_stride, t0, L, vec & kVecB, Bv[s]);
      load_seq<KT>(Crow[s], p.C_l_stride, t0, L, vec & kVecC, Cv[s]);
    }
#pragma unroll
    for (int r = 0; r < P; ++r) {
      const int64_t row = b * p.dim + d[r];
      float uv[KT], dv[KT], gv[KT];
      load_seq<KT>(fptr(p.u_ptr) + b * p.u_batch_stride + d[r] * p.u_d_stride, p.u_l_stride, t0, L, vec & kVecU, uv);
      load_seq<KT>(fptr(p.delta_ptr) + b * p.delta_batch_stride + d[r] * p.delta_d_stride, p.delta_l_stride, t0, L,
                   vec & kVecDelta, dv);
      load_seq<KT>(fptr(p.dout_ptr) + b * p.dout_batch_stride + d[r] * p.dout_d_stride, p.dout_l_stride, t0, L,
                   vec & kVecDout, gv);
      float h[S];
#pragma unroll
      for (int s = 0; s < S; ++s)
        h[s] = (c == 0 || lane + s * W >= N) ? 0.f : ws.states[(row * (n_chunks - 1) + c - 1) * N + lane + s * W];
      // Forward over the chunk: hs[k] is the state before step k, a[k] its decay; dy per step.
      float hs[KT][S], a[KT][S], dt[KT], dy[KT];
      float* du = static_cast<float*>(p.du_ptr) + row * L;
      float* ddelta = static_cast<float*>(p.ddelta_ptr) + row * L;
      {
        float zv[KT];
        if (p.z_ptr)
          load_seq<KT>(fptr(p.z_ptr) + b * p.z_batch_stride + d[r] * p.z_d_stride, p.z_l_stride, t0, L, vec & kVecZ,
                       zv);
#pragma unroll
        for (int k = 0; k < KT; ++k) {
          dt[k] = 0.f, dy[k] = 0.f;
          if (t0 + k >= L) break;
          const float dtk = p.delta_softplus ? softplus_f(dv[k] + bias[r]) : dv[k] + bias[r];
          dt[k] = dtk;
          float acc = 0.f;
#pragma unroll
          for (int s = 0; s < S; ++s) {
            a[k][s] = exp2f(dtk * A2[r][s]);
            hs[k][s] = h[s];
            h[s] = a[k][s] * h[s] + dtk * uv[k] * (Bv[s][k] * nmask[s]);
            acc += Cv[s][k] * h[s];
          }
          if (p.z_ptr) {
            const float y = row_sum<W>(acc) + Dd[r] * uv[k];
            const float sz = sigmoid_f(zv[k]);
            dy[k] = gv[k] * zv[k] * sz;
            if (row_ok[r] && (k % W) == lane)
              static_cast<float*>(p.dz_ptr)[row * L + t0 + k] = gv[k] * y * sz * (1.f + zv[k] * (1.f - sz));
          } else {
            dy[k] = gv[k];
          }
        }
      }
      // Backward over the chunk, last step first.
#pragma unroll
      for (int k = KT - 1; k >= 0; --k) {
        if (t0 + k >= L) continue;
        float s_du = 0.f, s_dd = 0.f;
#pragma unroll
        for (int s = 0; s < S; ++s) {
          const float Bk = Bv[s][k] * nmask[s];
          lam[r][s] = anext[r][s] * lam[r][s] + dy[k] * Cv[s][k];
          const float ah = a[k][s] * hs[k][s];
          const float h_t = ah + dt[k] * uv[k] * Bk;
          s_du += lam[r][s] * Bk;
          s_dd += lam[r][s] * (Bk * uv[k] + A[r][s] * ah);
          dA_acc[r][s] += lam[r][s] * dt[k] * ah;
          anext[r][s] = a[k][s];
          const float gb = row_ok[r] ? lam[r][s] * dt[k] * uv[k] : 0.f;
          const float gc = row_ok[r] ? dy[k] * h_t : 0.f;
          float& rb = red[0][rib][lane + s * W][k];
          float& rc = red[1][rib][lane + s * W][k];
          rb = r == 0 ? gb : rb + gb;
          rc = r == 0 ? gc : rc + gc;
        }
        s_du = row_sum<W>(s_du);
        s_dd = row_sum<W>(s_dd);
        // softplus'(x) = sigmoid(x) = 1 - exp(-softplus(x)); above 20 this rounds to 1, the identity's slope.
        const float ddk = p.delta_softplus ? s_dd * -expm1f(-dt[k]) : s_dd;
        if (row_ok[r] && (k % W) == lane) {
          du[t0 + k] = Dd[r] * dy[k] + dt[k] * s_du;
          ddelta[t0 + k] = ddk;
        }
        dD_acc[r] += dy[k] * uv[k];
        ddb_acc[r] += ddk;
      }
    }
    __syncthreads();
    // Fixed-order sum over the block's rows; step-minor items keep the global stores coalesced.
    for (int it = threadIdx.x; it < 2 * kNS * KT; it += kScanThreads) {
      const int which = it / (kNS * KT), n = (it % (kNS * KT)) / KT, k = it % KT;
      if (n >= N || t0 + k >= L) continue;
      float sum = 0.f;
#pragma unroll 8
      for (int rr = 0; rr < kRows; ++rr) sum += red[which][rr][n][k];
      const int64_t bg = b * p.ngroups + grp;
      if (tiles > 1)
        (which ? ws.dC_part : ws.dB_part)[((bg * tiles + tile) * N + n) * L + t0 + k] = sum;
      else
        static_cast<float*>(which ? p.dC_ptr : p.dB_ptr)[(bg * N + n) * L + t0 + k] = sum;
    }
    __syncthreads();
  }
#pragma unroll
  for (int r = 0; r < P; ++r) {
    if (!row_ok[r]) continue;
    const int64_t row = b * p.dim + d[r];
#pragma unroll
    for (int s = 0; s < S; ++s)
      if (lane + s * W < N) ws.dA_part[row * N + lane + s * W] = dA_acc[r][s];
    if (lane == 0 && ws.dD_part) ws.dD_part[row] = dD_acc[r];
    if (lane == 0 && ws.ddelta_bias_part) ws.ddelta_bias_part[row] = ddb_acc[r];
  }
}

// out[o, e] = sum over t of part[o, t, e], t in order: dB/dC over a group's blocks.
__global__ void reduce_tiles_kernel(const float* __restrict__ part, float* __restrict__ out, int64_t outer,
                                    int64_t tiles, int64_t inner) {
  for (int64_t i = blockIdx.x * static_cast<int64_t>(blockDim.x) + threadIdx.x; i < outer * inner;
       i += static_cast<int64_t>(gridDim.x) * blockDim.x) {
    const int64_t o = i / inner, e = i % inner;
    float s = 0.f;
    for (int64_t t = 0; t < tiles; ++t) s += part[(o * tiles + t) * inner + e];
    out[i] = s;
  }
}

// dA[d, n], dD[d], ddelta_bias[d]: per-row partials summed over the batch in order.
__global__ void reduce_batch_kernel(const SelectiveScanBwdParams p, ScanBwdWorkspace ws) {
  const int64_t nA = p.dim * p.dstate;
  for (int64_t i = blockIdx.x * static_cast<int64_t>(blockDim.x) + threadIdx.x; i < nA + 2 * p.dim;
       i += static_cast<int64_t>(gridDim.x) * blockDim.x) {
    const float* src = ws.dA_part;
    float* dst = static_cast<float*>(p.dA_ptr);
    int64_t e = i, stride = nA;
    if (i >= nA + p.dim) {
      src = ws.ddelta_bias_part, dst = static_cast<float*>(p.ddelta_bias_ptr), e = i - nA - p.dim, stride = p.dim;
    } else if (i >= nA) {
      src = ws.dD_part, dst = static_cast<float*>(p.dD_ptr), e = i - nA, stride = p.dim;
    }
    if (!dst) continue;
    float s = 0.f;
    for (int64_t b = 0; b < p.batch; ++b) s += src[b * stride + e];
    dst[e] = s;
  }
}

}  // namespace mdqn::ops::cuda::detail
