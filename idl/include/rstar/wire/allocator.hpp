#pragma once
// The C library's allocator, set up for samples of hundreds of kilobytes: inline grids.

#include <cstddef>
#include <string>

namespace rstar::wire {

/// The thresholds it sets. The mmap threshold is glibc's largest on 64-bit targets
/// (4 MiB × sizeof(long)), above the largest grid the wire allows (16 Mi cells); glibc's
/// per-thread heaps are at most 64 MiB, so what is freed in them in effect stays.
inline constexpr std::size_t kTunedMmapThreshold = 32u << 20;
inline constexpr std::size_t kTunedTrimThreshold = 64u << 20;

/// Process-wide, once, before the program's threads start: has glibc's malloc serve blocks of
/// up to 32 MiB from its heaps instead of a fresh mmap each, and keep what is freed instead of
/// handing it back at once. An inline 501×501 grid is a 251 kB buffer several times on its way
/// (the wire message, Cyclone's serialised sample, its reassembly, the planner's grid). By
/// default glibc maps such blocks until it has freed one, and trims a per-thread heap whenever
/// its free top passes twice its (adaptive) threshold: a process can fall into handing the
/// buffers back and faulting them in again, page by page, request after request (with TLB
/// shoot-downs of every core), which costs more than the copies themselves — on a virtual
/// machine many times more. The price: memory freed stays with the process, up to its peak use.
///
/// Does nothing with RSTAR_MALLOC_TUNING=off, when the environment sets the thresholds itself
/// (GLIBC_TUNABLES' glibc.malloc.mmap_threshold or trim_threshold, MALLOC_MMAP_THRESHOLD_ or
/// MALLOC_TRIM_THRESHOLD_: the user's choice wins), or on another C library. Returns what it
/// did, for a log line. Throws std::invalid_argument for RSTAR_MALLOC_TUNING other than on / off.
std::string tune_allocator_for_large_samples();

}  // namespace rstar::wire
