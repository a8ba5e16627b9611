#include "lightwell/progress.h"

#include <algorithm>
#include <cstdio>
#include <memory>
#include <unistd.h>

namespace lw {

namespace {
std::atomic<bool> g_enabled{true};
std::mutex g_observer_mutex;
std::shared_ptr<const Progress::Observer> g_observer;  // under g_observer_mutex
// Whether there is one: add() runs in hot parallel loops, and reads this without the lock.
std::atomic<bool> g_observed{false};

std::shared_ptr<const Progress::Observer> observer() {
  std::lock_guard<std::mutex> lock(g_observer_mutex);
  return g_observer;
}
}  // namespace

void Progress::set_observer(Observer o) {
  std::lock_guard<std::mutex> lock(g_observer_mutex);
  g_observer = o ? std::make_shared<const Observer>(std::move(o)) : nullptr;
  g_observed = bool(g_observer);
}

void Progress::set_enabled(bool enabled) { g_enabled = enabled; }
bool Progress::enabled() { return g_enabled && isatty(fileno(stderr)); }

Progress::Progress(std::string stage, std::size_t total)
    : stage_(std::move(stage)), total_(total ? total : 1), start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

Progress::~Progress() { finish(); }

void Progress::add(std::size_t units) {
  done_ += units;
  const bool show = enabled();
  if (!show && !g_observed) return;
  const auto now = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
  if (!lock.owns_lock() || now - last_draw_ < std::chrono::milliseconds(200)) return;
  last_draw_ = now;
  const auto obs = observer();
  if (show) draw(false);
  if (obs)
    (*obs)(stage_, std::min(1.0, double(done_) / double(total_)), std::chrono::duration<double>(now - start_).count(),
           false);
}

void Progress::finish() {
  std::lock_guard<std::mutex> lock(mutex_);
  if (finished_) return;
  finished_ = true;
  if (enabled()) draw(true);
  if (const auto obs = g_observed ? observer() : nullptr)
    (*obs)(stage_, 1.0, std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(), true);
}

void Progress::draw(bool final) {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double frac = final ? 1.0 : std::min(1.0, double(done_) / double(total_));
  char eta[32] = "--";
  if (final) std::snprintf(eta, sizeof eta, "done in %.1f s", elapsed);
  else if (frac > 0.01) std::snprintf(eta, sizeof eta, "ETA %.0f s", elapsed * (1 - frac) / frac);
  std::fprintf(stderr, "\r\033[K%-22s %5.1f%%  %s%s", stage_.c_str(), 100 * frac, eta, final ? "\n" : "");
  std::fflush(stderr);
}

}  // namespace lw
