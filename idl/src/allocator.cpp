#include "rstar/wire/allocator.hpp"

#include <cstdlib>
#include <string_view>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace rstar::wire {

namespace {

#if defined(__GLIBC__)
/// glibc's largest mmap threshold on 64-bit targets (4 MiB × sizeof(long)); above it, mallopt
/// refuses. The grids the wire allows (16 Mi cells) fit below it.
constexpr int kMmapThreshold = 32 * 1024 * 1024;
/// Free memory at the top of a heap is returned to the system only beyond this. glibc's
/// per-thread heaps are at most 64 MiB, so theirs in effect stays.
constexpr int kTrimThreshold = 64 * 1024 * 1024;
#endif

}  // namespace

std::string tune_allocator_for_large_samples() {
  if (const char* off = std::getenv("RSTAR_MALLOC_TUNING");
      off != nullptr && std::string_view(off) == "off") {
    return "allocator: the C library's defaults (RSTAR_MALLOC_TUNING=off)";
  }
#if defined(__GLIBC__)
  if (const char* tunables = std::getenv("GLIBC_TUNABLES")) {
    const std::string_view t(tunables);
    if (t.find("glibc.malloc.mmap_threshold") != std::string_view::npos ||
        t.find("glibc.malloc.trim_threshold") != std::string_view::npos) {
      return "allocator: as GLIBC_TUNABLES sets it";
    }
  }
  if (mallopt(M_MMAP_THRESHOLD, kMmapThreshold) != 1 ||
      mallopt(M_TRIM_THRESHOLD, kTrimThreshold) != 1) {
    return "allocator: glibc refused the thresholds; its defaults stay";
  }
  return "allocator: blocks up to 32 MiB from the heap, freed memory kept up to 64 MiB";
#else
  return "allocator: the C library's defaults (not glibc)";
#endif
}

}  // namespace rstar::wire
