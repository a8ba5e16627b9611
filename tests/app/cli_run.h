// Running the lightwell executable from a test: its exit status and what it printed.
#pragma once

#include "keep_outputs.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace lwtest {

inline std::string read_text(const std::filesystem::path &p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct CliRun {
  int status = -1;
  std::string output;
};

// Runs `lightwell ARGS` (LIGHTWELL_BINARY), output to `log`, waits, and returns its exit
// status and output.
inline CliRun lightwell(const std::string &args, const std::filesystem::path &log) {
  const std::string cmd = std::string(LIGHTWELL_BINARY) + " " + args + " > " + log.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  return {WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, read_text(log)};
}

// A fresh folder under the system's temporary directory, removed when the test ends.
class CliTempDir {
public:
  CliTempDir() {
    std::string t = (std::filesystem::temp_directory_path() / "lightwell_cli_XXXXXX").string();
    path_ = mkdtemp(t.data());
  }
  ~CliTempDir() {
    keep_outputs(path_);  // for the suite's NaN/Inf scan
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  CliTempDir(const CliTempDir &) = delete;
  CliTempDir &operator=(const CliTempDir &) = delete;
  const std::filesystem::path &path() const { return path_; }

private:
  std::filesystem::path path_;
};

// Starts `lightwell ARGS...` without waiting, its output to `log`; returns its pid.
inline pid_t spawn(const std::vector<std::string> &args, const std::filesystem::path &log) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<std::string> a{LIGHTWELL_BINARY};
    a.insert(a.end(), args.begin(), args.end());
    std::vector<char *> argv;
    for (auto &s : a) argv.push_back(s.data());
    argv.push_back(nullptr);
    FILE *f = std::fopen(log.c_str(), "w");
    dup2(fileno(f), 1);
    dup2(fileno(f), 2);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

}  // namespace lwtest
