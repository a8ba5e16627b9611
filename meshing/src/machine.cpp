// How much memory this process may still take: what meshing and the solvers check their
// estimates against before they start (available_memory_bytes in lightwell/meshing.h).
#include "lightwell/meshing.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

namespace lw {

namespace {

// The first number of `path` (a cgroup's memory.max, say), or 0 where there is none ("max").
double read_number(const char *path) {
  std::ifstream in(path);
  double v = 0;
  return (in >> v) ? v : 0.0;
}

double cgroup_room_bytes() {
  // cgroup v2: this process's group (its path from /proc/self/cgroup) or the root's.
  std::string group;
  std::ifstream cg("/proc/self/cgroup");
  for (std::string line; std::getline(cg, line);)
    if (line.rfind("0::", 0) == 0) group = line.substr(3);
  for (const std::string &dir : {"/sys/fs/cgroup" + group, std::string("/sys/fs/cgroup")}) {
    const double max = read_number((dir + "/memory.max").c_str());
    if (max > 0) return std::max(0.0, max - read_number((dir + "/memory.current").c_str()));
  }
  // cgroup v1.
  const double limit = read_number("/sys/fs/cgroup/memory/memory.limit_in_bytes");
  if (limit > 0 && limit < 1e18) return std::max(0.0, limit - read_number("/sys/fs/cgroup/memory/memory.usage_in_bytes"));
  return 0;
}

}  // namespace

double available_memory_bytes() {
  if (const char *gib = std::getenv("LIGHTWELL_MEMORY_AVAILABLE_GIB"); gib && *gib) {
    char *end = nullptr;
    const double v = std::strtod(gib, &end);
    if (end != gib && v > 0) return v * double(1ull << 30);
  }
  double avail = 0;
  std::ifstream in("/proc/meminfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("MemAvailable:", 0) == 0) {
      std::istringstream ss(line.substr(13));
      double kib = 0;
      if (ss >> kib) avail = kib * 1024.0;
    }
  const double cg = cgroup_room_bytes();
  if (cg > 0) avail = avail > 0 ? std::min(avail, cg) : cg;
  return avail;
}

}  // namespace lw
