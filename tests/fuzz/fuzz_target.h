// lightwell's fuzz targets: one per reader of outside bytes (docs/hardening.md).
//
// A target takes arbitrary bytes, puts them where the reader expects them (a file in a
// scratch folder, beside fixed companion files where the format references others) and
// reads them as lightwell would. A clean lw::InputError is the expected answer to bad
// bytes; anything else that escapes (another exception, a crash, a sanitizer report, a
// hang) is a finding. The same targets run under libFuzzer (scripts/fuzz, clang) and under
// the replay driver of the normal build (replay_main.cpp), which ctest runs over the seed
// corpus and every input that ever failed.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace lwfuzz {

using TargetFn = void (*)(std::string_view bytes);

// Registers a target by name at static initialisation (LW_FUZZ_TARGET below).
struct Registration {
  Registration(const char *name, TargetFn fn);
};

// The target's function, or nullptr. names() lists them all, space separated.
TargetFn find_target(const std::string &name);
std::string names();

// Runs a target on one input: returns "" when the reader accepted the bytes, the message
// when it refused them with an InputError; otherwise prints what escaped and aborts.
std::string run(TargetFn fn, std::string_view bytes);

// This process's scratch folder (in /dev/shm where there is one), made once and removed
// at exit; write() puts a file in it and returns its path.
const std::filesystem::path &scratch();
std::filesystem::path write(const std::string &name, std::string_view bytes);

}  // namespace lwfuzz

#define LW_FUZZ_TARGET(name)                                                          \
  static void lw_fuzz_##name(std::string_view bytes);                                 \
  static const ::lwfuzz::Registration lw_fuzz_reg_##name(#name, &lw_fuzz_##name);      \
  static void lw_fuzz_##name(std::string_view bytes)
