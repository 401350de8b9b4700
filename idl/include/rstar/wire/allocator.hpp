#pragma once
// The C library's allocator, set up for samples of hundreds of kilobytes: inline grids.

#include <string>

namespace rstar::wire {

/// Process-wide, once, before the program's threads start: has glibc's malloc serve blocks of
/// up to 32 MiB from its heaps instead of a fresh mmap each, and keep what is freed instead of
/// handing it back at once. An inline 501×501 grid is a 251 kB buffer several times on its way
/// (the wire message, Cyclone's serialised sample, its reassembly, the planner's grid); by
/// default each is mapped, faulted in page by page and unmapped again per request (with a TLB
/// shoot-down of every core), which costs more than the copy itself — on a virtual machine many
/// times more. The price: memory freed stays with the process, up to its peak use.
///
/// Does nothing with RSTAR_MALLOC_TUNING=off, when GLIBC_TUNABLES sets glibc.malloc.mmap_threshold
/// or trim_threshold (the user's choice wins), or on another C library. Returns what it did, for a
/// log line.
std::string tune_allocator_for_large_samples();

}  // namespace rstar::wire
