// Fused CPU selective scan compiled for the baseline x86-64 / generic build (SSE2 on x86-64).
#define MDQN_CPU_ISA_NS isa_default
#include "models/ops/selective_scan/selective_scan_cpu_kernel.h"

namespace mdqn::ops::cpu::isa_default {
template void selective_scan_fwd<float>(const SelectiveScanParams&);
template void selective_scan_fwd<double>(const SelectiveScanParams&);
template void selective_scan_bwd<float>(const SelectiveScanBwdParams&);
template void selective_scan_bwd<double>(const SelectiveScanBwdParams&);
}  // namespace mdqn::ops::cpu::isa_default
