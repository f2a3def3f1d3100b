// Run-time choice of the fused CPU kernel's instruction set (selective_scan_cpu_kernel.h).
#include "models/ops/selective_scan/selective_scan_cpu.h"

#include <atomic>

namespace mdqn::ops::cpu {

namespace isa_default {
template <typename T>
void selective_scan_fwd(const SelectiveScanParams& p);
template <typename T>
void selective_scan_bwd(const SelectiveScanBwdParams& p);
}  // namespace isa_default
#if defined(MDQN_SCAN_HAVE_AVX2)
namespace isa_avx2 {
template <typename T>
void selective_scan_fwd(const SelectiveScanParams& p);
template <typename T>
void selective_scan_bwd(const SelectiveScanBwdParams& p);
}  // namespace isa_avx2
#endif

namespace {

Isa detect() {
#if defined(MDQN_SCAN_HAVE_AVX2)
  if (__builtin_cpu_supports("fma") && __builtin_cpu_supports("avx2")) return Isa::kAvx2;
#endif
  return Isa::kDefault;
}

// An ISA is usable when the CPU has it: each level implies the ones below it.
bool supported(Isa isa) { return static_cast<int>(isa) <= static_cast<int>(detect()); }

std::atomic<Isa>& isa_slot() {
  static std::atomic<Isa> slot{detect()};
  return slot;
}

std::atomic<bool> row_kernels{true};

}  // namespace

Isa active_isa() { return isa_slot().load(std::memory_order_relaxed); }

bool force_isa(Isa isa) {
  if (!supported(isa)) return false;
  isa_slot().store(isa, std::memory_order_relaxed);
  return true;
}

const char* isa_name(Isa isa) {
  switch (isa) {
    case Isa::kAvx2: return "avx2+fma";
    default: return "default";
  }
}

bool row_kernels_enabled() { return row_kernels.load(std::memory_order_relaxed); }

void set_row_kernels(bool enabled) { row_kernels.store(enabled, std::memory_order_relaxed); }

template <typename T>
void selective_scan_fwd(const SelectiveScanParams& p) {
#if defined(MDQN_SCAN_HAVE_AVX2)
  if (active_isa() == Isa::kAvx2) return isa_avx2::selective_scan_fwd<T>(p);
#endif
  isa_default::selective_scan_fwd<T>(p);
}

template <typename T>
void selective_scan_bwd(const SelectiveScanBwdParams& p) {
#if defined(MDQN_SCAN_HAVE_AVX2)
  if (active_isa() == Isa::kAvx2) return isa_avx2::selective_scan_bwd<T>(p);
#endif
  isa_default::selective_scan_bwd<T>(p);
}

template void selective_scan_fwd<float>(const SelectiveScanParams&);
template void selective_scan_fwd<double>(const SelectiveScanParams&);
template void selective_scan_bwd<float>(const SelectiveScanBwdParams&);
template void selective_scan_bwd<double>(const SelectiveScanBwdParams&);

}  // namespace mdqn::ops::cpu
