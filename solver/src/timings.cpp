// OUTDIR/timings.json: how long a run took and the memory it held, kept apart from its
// results so that those compare byte for byte between runs (docs/outputs.md).
#include "lightwell/radiosity.h"

#include <nlohmann/json.hpp>
#include <sys/resource.h>

#include <algorithm>
#include <filesystem>

namespace lw {

double peak_resident_mib() {
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  return double(ru.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

void begin_outputs(const std::string &outdir) {
  namespace fs = std::filesystem;
  const fs::path dir(outdir);
  fs::create_directories(dir);
  fs::remove(dir / "report.json");  // throws if it cannot: the folder would lie
  // What a killed run left: its outputs' temporary files (write_file_atomic's NAME.tmpDIGITS).
  std::error_code ec;
  for (const fs::path &d : {dir, dir / "grids", dir / "annual"}) {
    if (!fs::is_directory(d, ec)) continue;
    for (const auto &e : fs::directory_iterator(d, ec)) {
      const std::string n = e.path().filename().string();
      const auto at = n.rfind(".tmp");
      if (at == std::string::npos || at + 4 == n.size() || !e.is_regular_file(ec)) continue;
      if (std::all_of(n.begin() + long(at) + 4, n.end(), [](char c) { return c >= '0' && c <= '9'; }))
        fs::remove(e.path(), ec);
    }
  }
}

void write_timings(const std::string &outdir, const std::vector<StageTime> &stages, double total_seconds,
                   const HierarchyStats *hierarchy) {
  nlohmann::json t;
  nlohmann::json list = nlohmann::json::array();
  for (const auto &s : stages) list.push_back({{"stage", s.stage}, {"seconds", s.seconds}});
  t["stages"] = list;
  t["total_seconds"] = total_seconds;
  t["peak_memory_mib"] = peak_resident_mib();
  if (hierarchy)
    t["hierarchy"] = {{"refine_seconds", hierarchy->refine_seconds},
                      {"visibility_thread_seconds", hierarchy->visibility_thread_seconds},
                      {"solve_seconds", hierarchy->solve_seconds}};
  write_file_atomic((std::filesystem::path(outdir) / "timings.json").string(), t.dump(2) + "\n");
}

}  // namespace lw
