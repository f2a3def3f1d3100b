#pragma once
// Fused CPU selective scan: one pass over L per (batch, channel), the N-lane state in a small local
// array, softplus / D / z applied inside the pass. Instantiated for float and double.
#include "models/ops/selective_scan/selective_scan_params.h"

namespace mdqn::ops::cpu {

/// Instruction set of the kernel in use: AVX2+FMA when the CPU has it (x86-64 builds), else the
/// baseline build, detected once. Results differ between the two in the last bits (FMA rounding);
/// each is deterministic on its own.
/// (An AVX-512 copy was measured on a Sapphire Rapids VM and was no faster: not kept.)
enum class Isa { kDefault, kAvx2 };
Isa active_isa();
/// For tests (e.g. AVX2 against the baseline build): pick the kernel for every later call; false (and
/// no change) if the CPU or build lacks it. Process-wide; not for use while another thread runs the op.
bool force_isa(Isa isa);
const char* isa_name(Isa isa);

/// Whether float32 rows with N = 8..64 in steps of 8 take the register-resident row kernels
/// (selective_scan_cpu_rows.h; on by default) or the generic N-lane loops every other case runs.
bool row_kernels_enabled();
/// For tests: the row kernels on or off for every later call (the two paths compared). Process-wide;
/// not for use while another thread runs the op.
void set_row_kernels(bool enabled);

/// Writes p.out_ptr. Work is split over (batch, group) pairs with at::parallel_for.
template <typename T>
void selective_scan_fwd(const SelectiveScanParams& p);

/// Writes every non-null gradient pointer of p. States are recomputed per (batch, channel) row, so
/// the forward saves nothing but its inputs. Deterministic: no atomics; per-batch partial sums of
/// dA / dD / ddelta_bias are reduced over the batch in a fixed order.
template <typename T>
void selective_scan_bwd(const SelectiveScanBwdParams& p);

}  // namespace mdqn::ops::cpu
