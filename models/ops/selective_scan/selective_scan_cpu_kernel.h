// Body of the fused CPU selective scan, compiled once per instruction set:
// each selective_scan_cpu_<isa>.cpp defines MDQN_CPU_ISA_NS and includes this file (ATen's
// CPU_CAPABILITY scheme). Legend: u, delta, z, out (Bsz, D, L); A (D, N); B, C (Bsz, G, N, L).
// The per-(batch, group) tasks are selective_scan_cpu_fwd_task.h and selective_scan_cpu_bwd_task.h;
// this file runs them over the batch and reduces the backward's partial sums in a fixed order.
#pragma once
#ifndef MDQN_CPU_ISA_NS
#error "define MDQN_CPU_ISA_NS before including selective_scan_cpu_kernel.h"
#endif
#include <ATen/Parallel.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "models/ops/selective_scan/selective_scan_cpu_bwd_task.h"
#include "models/ops/selective_scan/selective_scan_cpu_fwd_task.h"
#include "models/ops/selective_scan/selective_scan_params.h"

namespace mdqn::ops::cpu::MDQN_CPU_ISA_NS {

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
  part.dA.reset(new T[Bsz * Dm * N]);
  part.dD.reset(new T[Bsz * Dm]);
  part.dbias.reset(new T[Bsz * Dm]);
  at::parallel_for(0, Bsz * p.ngroups, 1, [&](int64_t begin, int64_t end) {
    std::vector<T> scratch;
    for (int64_t i = begin; i < end; ++i) bwd_task<T>(p, i / p.ngroups, i % p.ngroups, part, scratch);
  });
  // Fixed-order reduction over the batch, each element summed over b = 0, 1, ... in turn (in
  // parallel over channel ranges, which leaves that order alone): the same inputs give bit-identical
  // gradients.
  T* dA = static_cast<T*>(p.dA_ptr);
  T* dD = static_cast<T*>(p.dD_ptr);
  T* db = static_cast<T*>(p.ddelta_bias_ptr);
  at::parallel_for(0, Dm, std::max<int64_t>(1, 16384 / N), [&](int64_t d0, int64_t d1) {
    const int64_t n = (d1 - d0) * N;
    T* __restrict a = dA + d0 * N;
    std::fill(a, a + n, T(0));
    for (int64_t b = 0; b < Bsz; ++b) {
      const T* __restrict src = part.dA.get() + (b * Dm + d0) * N;
      for (int64_t i = 0; i < n; ++i) a[i] += src[i];
    }
    for (const auto& [dst, src] : {std::pair<T*, const T*>{dD, part.dD.get()}, {db, part.dbias.get()}}) {
      if (!dst) continue;
      std::fill(dst + d0, dst + d1, T(0));
      for (int64_t b = 0; b < Bsz; ++b)
        for (int64_t d = d0; d < d1; ++d) dst[d] += src[b * Dm + d];
    }
  });
}

}  // namespace mdqn::ops::cpu::MDQN_CPU_ISA_NS
