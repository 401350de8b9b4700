#include "rstar/wire/allocator.hpp"

#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace rstar::wire {

namespace {

/// True when the environment sets glibc's thresholds itself: GLIBC_TUNABLES, or the older
/// MALLOC_*_ variables glibc still honours.
bool user_sets_thresholds() {
  if (const char* tunables = std::getenv("GLIBC_TUNABLES")) {
    const std::string_view t(tunables);
    if (t.find("glibc.malloc.mmap_threshold") != std::string_view::npos ||
        t.find("glibc.malloc.trim_threshold") != std::string_view::npos) {
      return true;
    }
  }
  return std::getenv("MALLOC_MMAP_THRESHOLD_") != nullptr ||
         std::getenv("MALLOC_TRIM_THRESHOLD_") != nullptr;
}

}  // namespace

std::string tune_allocator_for_large_samples() {
  if (const char* setting = std::getenv("RSTAR_MALLOC_TUNING")) {
    const std::string_view v(setting);
    if (v == "off") return "allocator: the C library's defaults (RSTAR_MALLOC_TUNING=off)";
    if (v != "on") {
      throw std::invalid_argument("RSTAR_MALLOC_TUNING must be 'on' or 'off', not '" +
                                  std::string(v) + "'");
    }
  }
  if (user_sets_thresholds()) return "allocator: the thresholds the environment sets";
#if defined(__GLIBC__)
  if (mallopt(M_MMAP_THRESHOLD, static_cast<int>(kTunedMmapThreshold)) != 1 ||
      mallopt(M_TRIM_THRESHOLD, static_cast<int>(kTunedTrimThreshold)) != 1) {
    return "allocator: glibc refused the thresholds; its defaults stay";
  }
  return "allocator: blocks up to 32 MiB from the heap, freed memory kept up to 64 MiB";
#else
  return "allocator: the C library's defaults (not glibc)";
#endif
}

}  // namespace rstar::wire
