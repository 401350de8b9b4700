// rstar::wire::tune_allocator_for_large_samples: after it, a grid-sized block comes from glibc's
// heap instead of a fresh mapping; the user's opt-outs leave the allocator alone.

#include <gtest/gtest.h>
#include <malloc.h>

#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>

#include "rstar/wire/allocator.hpp"

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define RSTAR_SANITIZER_ALLOCATOR 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define RSTAR_SANITIZER_ALLOCATOR 1
#endif
#endif

namespace {

#if !defined(RSTAR_SANITIZER_ALLOCATOR)
/// Blocks glibc serves with mmap right now (each large malloc without the tuning is one).
std::size_t mapped_blocks() {
  return mallinfo2().hblks;
}

/// Allocates and touches `bytes`; returns how many mapped blocks that added while it was held.
std::size_t mappings_for_a_block_of(std::size_t bytes) {
  const std::size_t before = mapped_blocks();
  void* volatile block = std::malloc(bytes);  // volatile: the pair is not optimised away
  if (block == nullptr) return 0;
  std::memset(block, 1, bytes);
  const std::size_t during = mapped_blocks();
  std::free(block);
  return during - before;
}
#endif

/// The environment's say, with the value of `name` set for the call (restored after).
std::string tuned_with(const char* name, const char* value) {
  const char* before = std::getenv(name);
  const std::string saved = before ? before : "";
  setenv(name, value, 1);
  std::string what;
  try {
    what = rstar::wire::tune_allocator_for_large_samples();
  } catch (...) {
    before ? setenv(name, saved.c_str(), 1) : unsetenv(name);
    throw;
  }
  before ? setenv(name, saved.c_str(), 1) : unsetenv(name);
  return what;
}

// Each opt-out returns before the allocator is touched: this test runs under every build.
TEST(Allocator, TheOptOutsLeaveTheAllocatorAloneAndABadSettingIsRefused) {
  EXPECT_NE(tuned_with("RSTAR_MALLOC_TUNING", "off").find("RSTAR_MALLOC_TUNING=off"),
            std::string::npos);
  EXPECT_THROW(tuned_with("RSTAR_MALLOC_TUNING", "no"), std::invalid_argument);
  EXPECT_THROW(tuned_with("RSTAR_MALLOC_TUNING", "OFF"), std::invalid_argument);
  // The user's own thresholds win (glibc read them at start; here, our check of them).
  EXPECT_NE(tuned_with("GLIBC_TUNABLES", "glibc.malloc.trim_threshold=1048576").find("environment"),
            std::string::npos);
  EXPECT_NE(tuned_with("MALLOC_MMAP_THRESHOLD_", "131072").find("environment"), std::string::npos);
  EXPECT_NE(tuned_with("MALLOC_TRIM_THRESHOLD_", "131072").find("environment"), std::string::npos);
}

TEST(Allocator, AGridSizedBlockComesFromTheHeapAfterTuningAndNotBefore) {
#if defined(RSTAR_SANITIZER_ALLOCATOR)
  GTEST_SKIP() << "the sanitizer's allocator replaces glibc's malloc, whose thresholds this "
                  "test checks (the release build runs it)";
#else
  for (const char* name : {"GLIBC_TUNABLES", "MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_"}) {
    if (std::getenv(name) != nullptr) {
      GTEST_SKIP() << name << " is set: glibc's thresholds are the environment's, not the "
                   << "defaults this test starts from";
    }
  }
  // glibc maps a block above its mmap threshold (128 KiB at first) and, when such a block is
  // freed, raises the threshold to its size: so each check below uses a block larger than any
  // freed before, and none may exceed 32 MiB (the tuned threshold).
  constexpr std::size_t kMiB = 1u << 20;
  ASSERT_EQ(mappings_for_a_block_of(16 * kMiB), 1u) << "glibc's defaults map such a block";
  (void)tuned_with("RSTAR_MALLOC_TUNING", "off");
  EXPECT_EQ(mappings_for_a_block_of(17 * kMiB), 1u) << "opted out: still mapped";
  (void)tuned_with("MALLOC_TRIM_THRESHOLD_", "131072");
  EXPECT_EQ(mappings_for_a_block_of(18 * kMiB), 1u) << "the user's thresholds win: still mapped";

  EXPECT_NE(rstar::wire::tune_allocator_for_large_samples().find("32 MiB"), std::string::npos);
  EXPECT_EQ(mappings_for_a_block_of(20 * kMiB), 0u) << "tuned: from the heap, the first time";
  EXPECT_EQ(mappings_for_a_block_of(30 * kMiB), 0u) << "and a larger one, below 32 MiB";
#endif
}

}  // namespace
