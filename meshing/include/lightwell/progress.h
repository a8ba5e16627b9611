// lightwell — a progress line for long work: stage, percentage and ETA, on a terminal only.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <string>

namespace lw {

class Progress {
public:
  // Shown only when `enabled` (not --quiet) and standard error is a terminal.
  static void set_enabled(bool enabled);
  static bool enabled();

  // An observer of every stage, terminal or not (the Python package's callback): called with
  // the stage, the fraction done in [0, 1] and the seconds since the stage began, at most
  // every 200 ms and once more when the stage ends (done = true), from any thread. Null: none.
  using Observer = std::function<void(const std::string &stage, double fraction, double elapsed_s, bool done)>;
  static void set_observer(Observer observer);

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
