// lightwell — a progress line for long work: stage, percentage and ETA, on a terminal only.
#pragma once

#include <atomic>
#include <chrono>
#include <mutex>
#include <string>

namespace lw {

class Progress {
public:
  // Shown only when `enabled` (not --quiet) and standard error is a terminal.
  static void set_enabled(bool enabled);
  static bool enabled();

  // Starts a stage of `total` work units; update() may be called from any thread.
  Progress(std::string stage, std::size_t total);
  ~Progress();
  void add(std::size_t units = 1);
  void finish();

private:
  void draw(bool final);
  std::string stage_;
  std::size_t total_;
  std::atomic<std::size_t> done_{0};
  std::chrono::steady_clock::time_point start_, last_draw_;
  std::mutex mutex_;
  bool finished_ = false;
};

}  // namespace lw
