#include "core/allocator.h"

#include <malloc.h>

namespace mdqn::core {

namespace {
constexpr int kMmapThreshold = 256 << 20;  // allocations below 256 MiB come from the heap
constexpr int kTrimThreshold = 512 << 20;  // keep up to 512 MiB of freed heap mapped
}  // namespace

std::string tune_allocator() {
  mallopt(M_MMAP_THRESHOLD, kMmapThreshold);
  mallopt(M_TRIM_THRESHOLD, kTrimThreshold);
  return "glibc malloc, mmap threshold 256 MiB, trim threshold 512 MiB";
}

std::string allocator_env() {
  return "MALLOC_MMAP_THRESHOLD_=" + std::to_string(kMmapThreshold) + " MALLOC_TRIM_THRESHOLD_=" +
         std::to_string(kTrimThreshold);
}

}  // namespace mdqn::core
