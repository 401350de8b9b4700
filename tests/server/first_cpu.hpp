#pragma once
// The CPU-affinity tests' one helper: a mask of just the first CPU of another.

#include <sched.h>

namespace rstar::server::test {

/// The first CPU set in `set`, alone (empty if `set` is).
inline cpu_set_t first_cpu_of(const cpu_set_t& set) {
  cpu_set_t one;
  CPU_ZERO(&one);
  for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
    if (CPU_ISSET(cpu, &set)) {
      CPU_SET(cpu, &one);
      break;
    }
  }
  return one;
}

}  // namespace rstar::server::test
