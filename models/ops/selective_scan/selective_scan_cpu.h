#pragma once
// Fused CPU selective scan: one pass over L per (batch, channel), the N-lane state in a small local
// array, softplus / D / z applied inside the pass. Instantiated for float and double.
#include "models/ops/selective_scan/selective_scan_params.h"

namespace mdqn::ops::cpu {

/// Writes p.out_ptr. Work is split over (batch, group) pairs with at::parallel_for.
template <typename T>
void selective_scan_fwd(const SelectiveScanParams& p);

/// Writes every non-null gradient pointer of p. States are recomputed per (batch, channel) row, so
/// the forward saves nothing but its inputs. Deterministic: no atomics; per-batch partial sums of
/// dA / dD / ddelta_bias are reduced over the batch in a fixed order.
template <typename T>
void selective_scan_bwd(const SelectiveScanBwdParams& p);

}  // namespace mdqn::ops::cpu
