// The replay driver: runs a fuzz target over files and folders of inputs with the normal
// (g++) build, so that ctest replays the seed corpus and every input that ever failed
// without libFuzzer. Usage: lightwell_fuzz_replay [-v] TARGET PATH...; -v says of each input
// whether it was read or refused, and why (a seed that is refused explores little).
#include "fuzz_target.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

int main(int argc, char **argv) {
  const bool verbose = argc > 1 && std::string(argv[1]) == "-v";
  if (verbose) {
    --argc;
    ++argv;
  }
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s TARGET PATH...\ntargets: %s\n", argv[0], lwfuzz::names().c_str());
    return 2;
  }
  const lwfuzz::TargetFn fn = lwfuzz::find_target(argv[1]);
  if (!fn) {
    std::fprintf(stderr, "%s: no target \"%s\" (targets: %s)\n", argv[0], argv[1], lwfuzz::names().c_str());
    return 2;
  }
  std::vector<fs::path> inputs;
  for (int i = 2; i < argc; ++i) {
    std::error_code ec;
    if (fs::is_directory(argv[i], ec)) {
      for (const auto &e : fs::recursive_directory_iterator(argv[i]))
        if (e.is_regular_file() && e.path().filename().string()[0] != '.') inputs.push_back(e.path());
    } else if (fs::is_regular_file(argv[i], ec)) {
      inputs.emplace_back(argv[i]);
    } else {
      std::fprintf(stderr, "%s: %s is neither a file nor a folder\n", argv[0], argv[i]);
      return 2;
    }
  }
  std::sort(inputs.begin(), inputs.end());
  std::size_t accepted = 0;
  for (const auto &p : inputs) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    // Named first, so that a crash's last line says which input it was.
    std::fprintf(stderr, "%s\n", p.c_str());
    const std::string refused = lwfuzz::run(fn, ss.str());
    if (refused.empty()) ++accepted;
    if (verbose) std::fprintf(stderr, "  %s\n", refused.empty() ? "read" : ("refused: " + refused).c_str());
  }
  std::printf("%s: %zu inputs replayed (%zu read, %zu refused), none escaped as anything but an InputError\n",
              argv[1], inputs.size(), accepted, inputs.size() - accepted);
  return inputs.empty() ? 1 : 0;
}
