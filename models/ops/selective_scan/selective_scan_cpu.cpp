// Run-time choice of the fused CPU kernel's instruction set (selective_scan_cpu_kernel.h).
#include "models/ops/selective_scan/selective_scan_cpu.h"

#include <atomic>
#include <cstdlib>
#include <stdexcept>
#include <string>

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

// MDQN_SCAN_ISA=default|avx2 caps the kernel (e.g. to get the same bits on machines with
// different vector units); unknown values or levels the CPU lacks are an error, not a silent fallback.
Isa initial_isa() {
  const char* env = std::getenv("MDQN_SCAN_ISA");
  if (env == nullptr || *env == '\0') return detect();
  const std::string want(env);
  Isa isa = Isa::kDefault;
  if (want == "avx2") isa = Isa::kAvx2;
  else if (want != "default")
    throw std::invalid_argument("MDQN_SCAN_ISA: expected default or avx2, got '" + want + "'");
  if (!supported(isa))
    throw std::invalid_argument("MDQN_SCAN_ISA=" + want + ": this CPU or build has only " +
                                std::string(isa_name(detect())));
  return isa;
}

std::atomic<Isa>& isa_slot() {
  static std::atomic<Isa> slot{initial_isa()};
  return slot;
}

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

namespace {

// MDQN_SCAN_ROWS=0|1 (unset or empty: 1) picks the row kernels or the generic loops. The kernels read
// it per tile, inside parallel regions, so its value is checked here, once per call, before them:
// anything else is an error (as for MDQN_SCAN_ISA), not a silent "on".
void check_rows_env() {
  const char* env = std::getenv("MDQN_SCAN_ROWS");
  if (env && *env && !((env[0] == '0' || env[0] == '1') && env[1] == '\0'))
    throw std::invalid_argument(std::string("MDQN_SCAN_ROWS: expected 0 or 1, got '") + env + "'");
}

}  // namespace

template <typename T>
void selective_scan_fwd(const SelectiveScanParams& p) {
  check_rows_env();
#if defined(MDQN_SCAN_HAVE_AVX2)
  if (active_isa() == Isa::kAvx2) return isa_avx2::selective_scan_fwd<T>(p);
#endif
  isa_default::selective_scan_fwd<T>(p);
}

template <typename T>
void selective_scan_bwd(const SelectiveScanBwdParams& p) {
  check_rows_env();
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
