#pragma once
// Selective-scan backward kernels, float32 (the adjoint recurrence, states recomputed per chunk). A
// checkpoint pass (scan_fwd_kernel<..., true>) has stored the state entering every KT-step chunk;
// the gradient pass walks chunks last to first, rebuilds the chunk's states in registers from its
// checkpoint and runs the adjoint recurrence lambda_t = dy_t C_t + a_{t+1} lambda_{t+1} backwards.
// One block holds kRows channels of one (batch, group); dB/dC are summed over them in shared
// memory in a fixed order, then over blocks by reduce_partials_kernel
// (selective_scan_reduce_kernel.cuh); dA/dD/ddelta_bias are per-row partials summed over the batch
// by the same kernel. No atomics: repeated calls give equal bits.
#include "models/ops/selective_scan/selective_scan_kernel.cuh"

namespace mdqn::ops::cuda::detail {

// Decays from scan_decay<true>, as the checkpoint pass's.
template <int W, int S>
__global__ void __launch_bounds__(kScanThreads, 2)
    scan_bwd_kernel(const SelectiveScanBwdParams p, int vec, int64_t n_chunks, int64_t tiles, ScanBwdWorkspace ws) {
  constexpr int KT = chunk_for(S), kPer = per_lane<W, KT>();
  constexpr int kRows = kScanThreads / W, kNS = W * S, kKP = KT >= 4 ? KT + 1 : KT;  // +1: no bank conflicts
  __shared__ float red[2][kRows][kNS][kKP];
  __shared__ float4 bc[W == 1 ? 1 : kRows][KT];  // (dt, dt * u, dy, u) per step; W = 1 keeps them in registers
  const int lane = threadIdx.x % W, rib = threadIdx.x / W;
  const int64_t b = blockIdx.y, grp = blockIdx.x / tiles, tile = blockIdx.x % tiles;
  const int64_t L = p.seqlen, N = p.dstate;
  const int64_t j_row = tile * kRows + rib;
  const bool row_ok = j_row < p.dim_per_group;
  const int64_t d = grp * p.dim_per_group + (row_ok ? j_row : 0), row = b * p.dim + d;
  const float* Bg = fptr(p.B_ptr) + b * p.B_batch_stride + grp * p.B_group_stride;
  const float* Cg = fptr(p.C_ptr) + b * p.C_batch_stride + grp * p.C_group_stride;
  const float* u = fptr(p.u_ptr) + b * p.u_batch_stride + d * p.u_d_stride;
  const float* dl = fptr(p.delta_ptr) + b * p.delta_batch_stride + d * p.delta_d_stride;
  const float* gout = fptr(p.dout_ptr) + b * p.dout_batch_stride + d * p.dout_d_stride;
  const float* z = p.z_ptr ? fptr(p.z_ptr) + b * p.z_batch_stride + d * p.z_d_stride : nullptr;
  const float* Brow[S];
  const float* Crow[S];
  float nmask[S], A[S], A2[S], lam[S], anext[S], dA_acc[S];
#pragma unroll
  for (int s = 0; s < S; ++s) {
    const int n = lane + s * W;
    nmask[s] = n < N ? 1.f : 0.f;
    Brow[s] = Bg + (n < N ? n : 0) * p.B_n_stride;
    Crow[s] = Cg + (n < N ? n : 0) * p.C_n_stride;
    A[s] = n < N ? fptr(p.A_ptr)[d * p.A_d_stride + n * p.A_n_stride] : 0.f;
    A2[s] = A[s] * kLog2e;  // as in the forward, so the recomputed states match its bits
    lam[s] = 0.f, anext[s] = 1.f, dA_acc[s] = 0.f;
  }
  const float Dd = p.D_ptr ? fptr(p.D_ptr)[d * p.D_stride] : 0.f;
  const float bias = p.delta_bias_ptr ? fptr(p.delta_bias_ptr)[d * p.delta_bias_stride] : 0.f;
  float dD_acc = 0.f, ddb_acc = 0.f;  // over this lane's own steps; summed over the row at the end

  for (int64_t c = n_chunks - 1; c >= 0; --c) {
    const int64_t t0 = c * KT;
    if (c >= kAhead) {  // chunks run last to first: prefetch the one kAhead earlier
      const int64_t tp = t0 - kAhead * KT, tl = tp + step_of<W, KT>(lane, 0);
#pragma unroll
      for (int s = 0; s < S; ++s) {
        prefetch_l2(Brow[s] + tp * p.B_l_stride);
        prefetch_l2(Crow[s] + tp * p.C_l_stride);
        if (c > kAhead && lane + s * W < N) prefetch_l2(ws.states + (row * (n_chunks - 1) + c - kAhead - 1) * N + lane + s * W);
      }
      prefetch_l2(u + tl * p.u_l_stride);
      prefetch_l2(dl + tl * p.delta_l_stride);
      prefetch_l2(gout + tl * p.dout_l_stride);
      if (z) prefetch_l2(z + tl * p.z_l_stride);
    }
    float Bv[S][KT], Cv[S][KT];
#pragma unroll
    for (int s = 0; s < S; ++s) {
      load_seq<KT>(Brow[s], p.B_l_stride, t0, L, vec & kVecB, Bv[s]);
      load_seq<KT>(Crow[s], p.C_l_stride, t0, L, vec & kVecC, Cv[s]);
    }
    float h[S];
#pragma unroll
    for (int s = 0; s < S; ++s)
      h[s] = (c == 0 || lane + s * W >= N) ? 0.f : ws.states[(row * (n_chunks - 1) + c - 1) * N + lane + s * W];
    // This lane's steps: dt, the gated upstream gradient dy, and the loads, once per row.
    float uo[kPer], go[kPer], zo[kPer], dto[kPer], dyo[kPer];
    if constexpr (W > 1) __syncwarp();  // the previous chunk's reads of bc are done
#pragma unroll
    for (int j = 0; j < kPer; ++j) {
      const int64_t t = t0 + step_of<W, KT>(lane, j);
      const bool ok = t < L;
      uo[j] = ok ? u[t * p.u_l_stride] : 0.f;
      go[j] = ok ? gout[t * p.dout_l_stride] : 0.f;
      zo[j] = (z && ok) ? z[t * p.z_l_stride] : 0.f;
      const float x = (ok ? dl[t * p.delta_l_stride] : 0.f) + bias;
      dto[j] = p.delta_softplus ? softplus_f(x) : x;
      dyo[j] = z ? go[j] * zo[j] * sigmoid_f(zo[j]) : go[j];
      if constexpr (W > 1) bc[rib][step_of<W, KT>(lane, j)] = make_float4(dto[j], dto[j] * uo[j], dyo[j], uo[j]);
    }
    if constexpr (W > 1) __syncwarp();
    const auto step_vals = [&](int k) {
      if constexpr (W == 1) return make_float4(dto[k], dto[k] * uo[k], dyo[k], uo[k]);
      else return bc[rib][k];
    };
    // Forward over the chunk: hs[k] is the state before step k, a[k] its decay.
    float hs[KT][S], a[KT][S], acc[KT];
#pragma unroll
    for (int k = 0; k < KT; ++k) {
      acc[k] = 0.f;
      if (t0 + k >= L) continue;
      const float4 q = step_vals(k);
#pragma unroll
      for (int s = 0; s < S; ++s) {
        a[k][s] = scan_decay<true>(q.x * A2[s]);
        hs[k][s] = h[s];
        h[s] = a[k][s] * h[s] + q.y * (Bv[s][k] * nmask[s]);
        acc[k] += Cv[s][k] * h[s];
      }
    }
    if (z) {
      reduce_scatter<W, KT>(acc, lane);
#pragma unroll
      for (int j = 0; j < kPer; ++j) {
        const int64_t t = t0 + step_of<W, KT>(lane, j);
        if (!row_ok || !owner_lane<W, KT>(lane) || t >= L) continue;
        const float y = acc[j] + Dd * uo[j], sz = sigmoid_f(zo[j]);
        static_cast<float*>(p.dz_ptr)[row * L + t] = go[j] * y * sz * (1.f + zo[j] * (1.f - sz));
      }
    }
    // Backward over the chunk, last step first: lambda_t = dy_t C_t + a_{t+1} lambda_{t+1}.
    float sdu[KT], sdd[KT];
#pragma unroll
    for (int k = KT - 1; k >= 0; --k) {
      sdu[k] = 0.f, sdd[k] = 0.f;
      if (t0 + k >= L) continue;
      const float4 q = step_vals(k);  // dt, dt u, dy, u
#pragma unroll
      for (int s = 0; s < S; ++s) {
        const float Bk = Bv[s][k] * nmask[s];
        lam[s] = anext[s] * lam[s] + q.z * Cv[s][k];
        const float ah = a[k][s] * hs[k][s];
        sdu[k] += lam[s] * Bk;
        sdd[k] += lam[s] * (Bk * q.w + A[s] * ah);
        dA_acc[s] += lam[s] * q.x * ah;
        anext[s] = a[k][s];
        red[0][rib][lane + s * W][k] = row_ok ? lam[s] * q.y : 0.f;
        red[1][rib][lane + s * W][k] = row_ok ? q.z * (ah + q.y * Bk) : 0.f;
      }
    }
    reduce_scatter<W, KT>(sdu, lane);
    reduce_scatter<W, KT>(sdd, lane);
#pragma unroll
    for (int j = 0; j < kPer; ++j) {
      const int64_t t = t0 + step_of<W, KT>(lane, j);
      if (!owner_lane<W, KT>(lane) || t >= L) continue;
      // softplus'(x) = sigmoid(x) = 1 - exp(-softplus(x)); above 20 this rounds to 1, the identity's slope.
      const float ddk = p.delta_softplus ? sdd[j] * -expm1f(-dto[j]) : sdd[j];
      if (row_ok) {
        static_cast<float*>(p.du_ptr)[row * L + t] = Dd * dyo[j] + dto[j] * sdu[j];
        static_cast<float*>(p.ddelta_ptr)[row * L + t] = ddk;
      }
      dD_acc += dyo[j] * uo[j];
      ddb_acc += ddk;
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
  dD_acc = row_sum<W>(dD_acc);
  ddb_acc = row_sum<W>(ddb_acc);
  if (!row_ok) return;
#pragma unroll
  for (int s = 0; s < S; ++s)
    if (lane + s * W < N) ws.dA_part[row * N + lane + s * W] = dA_acc[s];
  if (lane == 0 && ws.dD_part) ws.dD_part[row] = dD_acc;
  if (lane == 0 && ws.ddelta_bias_part) ws.ddelta_bias_part[row] = ddb_acc;
}

}  // namespace mdqn::ops::cuda::detail
