// usable_cores: the CPU affinity mask capped by the cgroup CPU quota, v2 or v1.

#include <sched.h>

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "rstar/server/server.hpp"

namespace rstar::server {
namespace {

namespace fs = std::filesystem;

std::optional<std::string> read_first_line(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return std::nullopt;
  std::string line;
  if (!std::getline(in, line)) return std::nullopt;
  return line;
}

std::optional<std::int64_t> parse_int(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

/// CPUs of a quota, rounded up; nullopt for "no quota" or nonsense.
std::optional<std::size_t> cpus_of(std::int64_t quota, std::int64_t period) {
  if (quota <= 0 || period <= 0) return std::nullopt;
  return static_cast<std::size_t>((quota + period - 1) / period);
}

/// cgroup v2: "<quota> <period>" or "max <period>".
std::optional<std::size_t> read_cpu_max(const fs::path& dir) {
  const auto line = read_first_line(dir / "cpu.max");
  if (!line) return std::nullopt;
  std::istringstream in(*line);
  std::string quota, period;
  if (!(in >> quota >> period) || quota == "max") return std::nullopt;
  const auto q = parse_int(quota);
  const auto p = parse_int(period);
  if (!q || !p) return std::nullopt;
  return cpus_of(*q, *p);
}

/// cgroup v1: cpu.cfs_quota_us (-1 = none) over cpu.cfs_period_us.
std::optional<std::size_t> read_cfs(const fs::path& dir) {
  const auto quota = read_first_line(dir / "cpu.cfs_quota_us");
  const auto period = read_first_line(dir / "cpu.cfs_period_us");
  if (!quota || !period) return std::nullopt;
  const auto q = parse_int(*quota);
  const auto p = parse_int(*period);
  if (!q || !p) return std::nullopt;
  return cpus_of(*q, *p);
}

/// The process's cgroup paths from /proc/self/cgroup: the v2 path ("0::/x") and the v1 path of
/// the hierarchy that holds the cpu controller ("4:cpu,cpuacct:/x").
struct Membership {
  std::string v2 = "/";
  std::string v1_cpu = "/";
};

Membership read_membership(const fs::path& file) {
  Membership m;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    const auto first = line.find(':');
    if (first == std::string::npos) continue;
    const auto second = line.find(':', first + 1);
    if (second == std::string::npos) continue;
    const std::string_view controllers(line.data() + first + 1, second - first - 1);
    const std::string path = line.substr(second + 1);
    if (line.compare(0, first, "0") == 0 && controllers.empty()) {
      m.v2 = path;
      continue;
    }
    std::size_t pos = 0;
    while (pos <= controllers.size()) {
      const auto comma = std::min(controllers.find(',', pos), controllers.size());
      if (controllers.substr(pos, comma - pos) == "cpu") m.v1_cpu = path;
      pos = comma + 1;
    }
  }
  return m;
}

/// `base` joined with the cgroup path, then each ancestor up to `base` itself.
std::vector<fs::path> self_and_ancestors(const fs::path& base, const std::string& cgroup) {
  std::vector<fs::path> dirs;
  fs::path rel = fs::path(cgroup).relative_path().lexically_normal();
  // A path that climbs out of the mount (a cgroup namespace's "/.." entries) means we see only
  // our own subtree: the mount's root is our cgroup.
  if (!rel.empty() && *rel.begin() == "..") rel.clear();
  for (;;) {
    dirs.push_back(rel.empty() || rel == "." ? base : base / rel);
    if (rel.empty() || rel == ".") break;
    rel = rel.parent_path();
  }
  return dirs;
}

template <class Read>
void take_min(std::optional<std::size_t>& best, const std::vector<fs::path>& dirs, Read read) {
  for (const auto& dir : dirs) {
    if (const auto v = read(dir); v && (!best || *v < *best)) best = v;
  }
}

std::size_t affinity_count() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return 0;
  return static_cast<std::size_t>(CPU_COUNT(&set));
}

}  // namespace

std::size_t cgroup_cpu_limit(const CpuLimitSources& sources) {
  const fs::path& root = sources.cgroup_root;
  const Membership m = read_membership(sources.proc_self_cgroup);
  std::optional<std::size_t> best;
  // v2: the unified mount is the root itself, or root/unified on a hybrid v1 + v2 host.
  for (const fs::path& base : {root, root / "unified"}) {
    take_min(best, self_and_ancestors(base, m.v2), read_cpu_max);
  }
  for (const fs::path& base : {root / "cpu", root / "cpu,cpuacct", root / "cpuacct,cpu", root}) {
    take_min(best, self_and_ancestors(base, m.v1_cpu), read_cfs);
  }
  return best.value_or(0);
}

std::size_t usable_cores(const CpuLimitSources& sources) {
  std::size_t cores = sources.affinity_override != 0 ? sources.affinity_override : affinity_count();
  if (cores == 0) cores = 1;
  if (const std::size_t quota = cgroup_cpu_limit(sources); quota != 0) {
    cores = std::min(cores, quota);
  }
  return std::max<std::size_t>(cores, 1);
}

}  // namespace rstar::server
