// Fused CPU selective scan compiled for AVX2 + FMA, chosen at run time on CPUs that have both.
#define MDQN_CPU_ISA_NS isa_avx2
#include "models/ops/selective_scan/selective_scan_cpu_kernel.h"

namespace mdqn::ops::cpu::isa_avx2 {
template void selective_scan_fwd<float>(const SelectiveScanParams&);
template void selective_scan_fwd<double>(const SelectiveScanParams&);
template void selective_scan_bwd<float>(const SelectiveScanBwdParams&);
template void selective_scan_bwd<double>(const SelectiveScanBwdParams&);
}  // namespace mdqn::ops::cpu::isa_avx2
