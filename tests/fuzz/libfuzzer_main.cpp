// libFuzzer's entry point for one target, named at compile time (LW_FUZZ_NAME).
#include "fuzz_target.h"

#include <cstdio>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size) {
  static const lwfuzz::TargetFn fn = [] {
    const lwfuzz::TargetFn f = lwfuzz::find_target(LW_FUZZ_NAME);
    if (!f) {
      std::fprintf(stderr, "no fuzz target %s\n", LW_FUZZ_NAME);
      std::abort();
    }
    return f;
  }();
  lwfuzz::run(fn, std::string_view(reinterpret_cast<const char *>(data), size));
  return 0;
}
