// Body of the fused CPU selective scan (spec §3.2, §4.1, §4.3), compiled once per instruction set:
// each selective_scan_cpu_<isa>.cpp defines MDQN_SCAN_ISA and includes this file (ATen's
// CPU_CAPABILITY scheme). Legend: u, delta, z, out (Bsz, D, L); A (D, N); B, C (Bsz, G, N, L).
// The per-(batch, group) tasks are selective_scan_cpu_fwd_task.h and selective_scan_cpu_bwd_task.h;
// this file runs them over the batch and reduces the backward's partial sums in a fixed order.
#pragma once
#ifndef MDQN_SCAN_ISA
#error "define MDQN_SCAN_ISA before including selective_scan_cpu_kernel.h"
#endif
#include <ATen/Parallel.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "models/ops/selective_scan/selective_scan_cpu_bwd_task.h"
#include "models/ops/selective_scan/selective_scan_cpu_fwd_task.h"
#include "models/ops/selective_scan/selective_scan_params.h"

namespace mdqn::ops::cpu::MDQN_SCAN_ISA {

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

}  // namespace mdqn::ops::cpu::MDQN_SCAN_ISA
