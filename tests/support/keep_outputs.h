// Keeping the suite's outputs for the NaN/Inf scan (tests/support/scan_outputs.cpp).
//
// ctest sets LIGHTWELL_SCAN_OUTPUTS for every test; a test's temporary folder then, before
// it is removed, hard-links (or copies) what lightwell wrote into a folder of its own under
// it, and the suite's last test (scan_outputs) reads every one of those files. What
// lightwell wrote is every file of a folder holding a report.json or a summary.json (an
// OUTDIR or an OUTROOT, and their subfolders) and every image (.exr, .hdr), wherever it is.
// Outside ctest (a test binary run by hand) nothing is kept.
#pragma once

#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace lwtest {

inline void keep_outputs(const std::filesystem::path &dir) {
  namespace fs = std::filesystem;
  const char *root = std::getenv("LIGHTWELL_SCAN_OUTPUTS");
  std::error_code ec;
  if (!root || !*root || !fs::is_directory(dir, ec)) return;
  static std::atomic<int> count{0};
  const fs::path into = fs::path(root) / (std::to_string(::getpid()) + "-" + std::to_string(count++));
  auto keep = [&](const fs::path &file) {
    std::error_code e;
    const fs::path to = into / fs::relative(file, dir, e);
    fs::create_directories(to.parent_path(), e);
    fs::create_hard_link(file, to, e);
    if (e) fs::copy_file(file, to, fs::copy_options::overwrite_existing, e);
  };
  auto is_output_dir = [](const fs::path &d) {
    std::error_code e;
    return fs::exists(d / "report.json", e) || fs::exists(d / "summary.json", e);
  };
  auto keep_all = [&](const fs::path &d) {
    std::error_code e;
    for (auto f = fs::recursive_directory_iterator(d, e); !e && f != fs::recursive_directory_iterator(); f.increment(e))
      if (f->is_regular_file(e)) keep(f->path());
  };
  if (is_output_dir(dir)) return keep_all(dir);
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (it->is_directory(ec) && is_output_dir(it->path())) {
      keep_all(it->path());
      it.disable_recursion_pending();
    } else if (it->is_regular_file(ec)) {
      const std::string ext = it->path().extension().string();
      if (ext == ".exr" || ext == ".hdr") keep(it->path());
    }
  }
}

}  // namespace lwtest
