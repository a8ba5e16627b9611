// The registry of fuzz targets, the scratch folder and the rule for what is a finding.
#include "fuzz_target.h"

#include "lightwell/scene.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <map>
#include <system_error>

namespace lwfuzz {

namespace fs = std::filesystem;

namespace {

std::map<std::string, TargetFn> &registry() {
  static std::map<std::string, TargetFn> targets;
  return targets;
}

struct Scratch {
  fs::path path;
  Scratch() {
    std::error_code ec;
    const fs::path base = fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
    path = base / ("lightwell-fuzz-" + std::to_string(::getpid()));
    fs::create_directories(path);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

}  // namespace

Registration::Registration(const char *name, TargetFn fn) { registry()[name] = fn; }

TargetFn find_target(const std::string &name) {
  const auto it = registry().find(name);
  return it == registry().end() ? nullptr : it->second;
}

std::string names() {
  std::string out;
  for (const auto &[name, fn] : registry()) out += (out.empty() ? "" : " ") + name;
  return out;
}

std::string run(TargetFn fn, std::string_view bytes) {
  try {
    fn(bytes);
    return "";
  } catch (const lw::InputError &e) {
    // The expected answer to bad bytes: a message naming the file, the place and the fault.
    return e.what();
  } catch (const std::exception &e) {
    // Anything else reaches the user as a bare "lightwell: error: stoi" or worse.
    std::fprintf(stderr, "lightwell fuzz: not an InputError: %s\n", e.what());
    std::abort();
  }
}

const fs::path &scratch() {
  static const Scratch s;
  return s.path;
}

fs::path write(const std::string &name, std::string_view bytes) {
  const fs::path p = scratch() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
  return p;
}

}  // namespace lwfuzz
