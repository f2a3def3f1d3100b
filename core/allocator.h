#pragma once
// glibc malloc tuning for LibTorch training loops. With the default thresholds, autograd temporaries
// of a few hundred KB are unmapped and page-faulted back on every update (thousands of faults per
// Mamba update; shared/design/performance-notes.md). Raising the mmap and trim thresholds keeps them.
#include <string>

namespace mdqn::core {

/// Applies the tuning to this process (idempotent). Returns a one-line description for reports.
std::string tune_allocator();

/// The same setting as environment variables for child processes (glibc reads MALLOC_*_ at start):
/// "MALLOC_MMAP_THRESHOLD_=... MALLOC_TRIM_THRESHOLD_=...".
std::string allocator_env();

}  // namespace mdqn::core
