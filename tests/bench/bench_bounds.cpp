// What one request can cost a worker (issue 14, item 2): weighted A* at w ∈ {1, 3, 10, 100, 1000}
// and R* at its extreme accepted K, Δ and m on a 4096² grid with a long wall (start and goal on
// either side, so the search must go around), with a 3000 ms timeout. Each run is a forked child
// process, so runs do not share a heap: it builds the grid, sets the server's malloc thresholds
// (idl/src/allocator.cpp), plans once and reports wall time, status, expansions, peak RSS (VmHWM)
// and RSS after the reply, after Engine::trim(0) + malloc_trim(0) where the engine has trim().
// Prints figures; not a test. Uses only the public Engine API, so the same source builds against
// older cores (their rows show "-" for what they lack).
//
//   rstar_bounds_bench [--runs N] [--side S] [--timeout-ms T] [--only SUBSTRING]

#include <malloc.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "rstar/core/planner.hpp"

namespace {

using namespace rstar::core;

struct Case {
  std::string name;
  Algorithm algorithm;
  double weight;
  RStarParams rstar;
  RStarVariant variant = RStarVariant::tail_safe;
};

struct Sample {
  double wall_ms = 0;
  double cpu_ms = 0;  ///< user + system time of the plan (the machine may be shared)
  std::uint64_t expansions = 0;
  std::uint64_t local_expansions = 0;
  Status status = Status::no_path;
  long rss_before_kb = 0;
  long hwm_kb = 0;
  long rss_after_kb = 0;
  long rss_trimmed_kb = -1;
  long long workspace = -1;
  long long bound = -1;
};

double cpu_now_ms() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) * 1e3 +
         static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) / 1e3;
}

long status_kb(const char* key) {
  FILE* f = std::fopen("/proc/self/status", "r");
  if (f == nullptr) return -1;
  char line[256];
  long kb = -1;
  const std::size_t n = std::strlen(key);
  while (std::fgets(line, sizeof line, f) != nullptr) {
    if (std::strncmp(line, key, n) == 0) {
      kb = std::strtol(line + n, nullptr, 10);
      break;
    }
  }
  std::fclose(f);
  return kb;
}

// Engine::trim and friends exist from the bounded-work core on; older cores report "-".
template <class E>
long long workspace_of(const E& e) {
  if constexpr (requires { e.workspace_bytes(); }) {
    return static_cast<long long>(e.workspace_bytes());
  } else {
    return -1;
  }
}
template <class E>
bool trim_all(E& e) {
  if constexpr (requires { e.trim(std::size_t{0}); }) {
    e.trim(0);
    return true;
  } else {
    return false;
  }
}
template <class E>
long long bound_of(std::size_t width, std::size_t height) {
  if constexpr (requires { E::workspace_bound(width, height); }) {
    return static_cast<long long>(E::workspace_bound(width, height));
  } else {
    return -1;
  }
}

Sample run_child(const Case& c, int side, int timeout_ms) {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
  Grid grid(side, side);
  // A wall down the middle with a gap at the far end.
  const int wall_x = side / 2;
  for (int y = 0; y < side - 8; ++y)
    grid.set_blocked({wall_x, y}, true);
  Query q;
  q.start = {wall_x - 50, 8};
  q.goal = {wall_x + 50, 8};
  q.algorithm = c.algorithm;
  q.weight = c.weight;
  q.rstar = c.rstar;
  q.variant = c.variant;
  Engine engine;
  Sample s;
  s.rss_before_kb = status_kb("VmRSS:");
  const double cpu0 = cpu_now_ms();
  const auto t0 = std::chrono::steady_clock::now();
  const PlanResult r =
      engine.plan(grid, q, Budget::with_timeout(std::chrono::milliseconds(timeout_ms)));
  s.wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  s.cpu_ms = cpu_now_ms() - cpu0;
  s.status = r.status;
  s.expansions = r.telemetry.expansions;
  s.local_expansions = r.telemetry.local_expansions;
  s.hwm_kb = status_kb("VmHWM:");
  s.rss_after_kb = status_kb("VmRSS:");
  s.workspace = workspace_of(engine);
  s.bound = bound_of<Engine>(static_cast<std::size_t>(side), static_cast<std::size_t>(side));
  if (trim_all(engine)) {
    malloc_trim(0);
    s.rss_trimmed_kb = status_kb("VmRSS:");
  }
  return s;
}

bool run_forked(const Case& c, int side, int timeout_ms, Sample& out) {
  int fds[2];
  if (pipe(fds) != 0) return false;
  const pid_t pid = fork();
  if (pid < 0) return false;
  if (pid == 0) {
    close(fds[0]);
    const Sample s = run_child(c, side, timeout_ms);
    const ssize_t n = write(fds[1], &s, sizeof s);
    _exit(n == static_cast<ssize_t>(sizeof s) ? 0 : 1);
  }
  close(fds[1]);
  const ssize_t n = read(fds[0], &out, sizeof out);
  close(fds[0]);
  int st = 0;
  waitpid(pid, &st, 0);
  return n == static_cast<ssize_t>(sizeof out) && WIFEXITED(st) && WEXITSTATUS(st) == 0;
}

std::string mb(long kb) {
  if (kb < 0) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f", static_cast<double>(kb) / 1024.0);
  return buf;
}
std::string mb_bytes(long long b) {
  if (b < 0) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f", static_cast<double>(b) / (1024.0 * 1024.0));
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 3;
  int side = 4096;
  int timeout_ms = 3000;
  std::vector<std::string> only;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--runs") == 0 && i + 1 < argc) {
      runs = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--side") == 0 && i + 1 < argc) {
      side = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--timeout-ms") == 0 && i + 1 < argc) {
      timeout_ms = std::atoi(argv[++i]);
    } else if (std::strcmp(argv[i], "--only") == 0 && i + 1 < argc) {
      only.emplace_back(argv[++i]);
    } else {
      std::fprintf(stderr, "usage: %s [--runs N] [--side S] [--timeout-ms T] [--only SUBSTRING]\n",
                   argv[0]);
      return 2;
    }
  }
  // R*'s accepted extremes (validate): K ≤ 100000 (clamped to the circle's cells), Δ ≤ 1e9 cost
  // units (the radius is clamped to the grid's largest side), m any positive integer.
  constexpr std::int64_t kHugeM = INT64_MAX;
  const std::vector<Case> cases = {
      {"wastar w=1", Algorithm::wastar, 1.0, {}},
      {"wastar w=3", Algorithm::wastar, 3.0, {}},
      {"wastar w=10", Algorithm::wastar, 10.0, {}},
      {"wastar w=100", Algorithm::wastar, 100.0, {}},
      {"wastar w=1000", Algorithm::wastar, 1000.0, {}},
      {"rstar K=1e5 Δ=1e9 m=max", Algorithm::rstar, 0, {100'000, 1e9, kHugeM}},
      {"rstar K=1e5 Δ=5000 m=max", Algorithm::rstar, 0, {100'000, 5000, kHugeM}},
      {"rstar K=1e5 Δ=5000 m=max w=1000", Algorithm::rstar, 1000.0, {100'000, 5000, kHugeM}},
      {"rstar paper K=1e5 Δ=5000 m=max",
       Algorithm::rstar,
       0,
       {100'000, 5000, kHugeM},
       RStarVariant::paper},
      {"rstar K=1 Δ=10 m=1", Algorithm::rstar, 0, {1, 10, 1}},
  };
  std::printf(
      "%d×%d grid, wall at x=%d with a gap at the far end, timeout %d ms, %d run(s) each "
      "(medians; a forked process per run)\n\n",
      side, side, side / 2, timeout_ms, runs);
  std::printf(
      "| case | status | wall ms | CPU ms | expansions (top + local) | RSS before MB | peak RSS MB "
      "| "
      "RSS after MB | after trim MB | workspace MB | bound MB |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|\n");
  for (const Case& c : cases) {
    if (!only.empty() && std::none_of(only.begin(), only.end(), [&](const std::string& o) {
          return c.name.find(o) != std::string::npos;
        })) {
      continue;
    }
    std::vector<Sample> samples;
    for (int i = 0; i < runs; ++i) {
      Sample s;
      if (run_forked(c, side, timeout_ms, s)) samples.push_back(s);
    }
    if (samples.empty()) {
      std::printf("| %s | (child failed) |||||||\n", c.name.c_str());
      continue;
    }
    std::sort(samples.begin(), samples.end(),
              [](const Sample& a, const Sample& b) { return a.wall_ms < b.wall_ms; });
    const Sample& m = samples[samples.size() / 2];
    long hwm = 0;
    for (const Sample& s : samples)
      hwm = std::max(hwm, s.hwm_kb);
    std::printf("| %s | %s | %.0f | %.0f | %llu + %llu | %s | %s | %s | %s | %s | %s |\n",
                c.name.c_str(), std::string(to_string(m.status)).c_str(), m.wall_ms, m.cpu_ms,
                static_cast<unsigned long long>(m.expansions),
                static_cast<unsigned long long>(m.local_expansions), mb(m.rss_before_kb).c_str(),
                mb(hwm).c_str(), mb(m.rss_after_kb).c_str(), mb(m.rss_trimmed_kb).c_str(),
                mb_bytes(m.workspace).c_str(), mb_bytes(m.bound).c_str());
    std::fflush(stdout);
  }
  return 0;
}
