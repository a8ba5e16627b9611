// Progress of an iterative solve: the fall of its residual from its first value to the
// tolerance, on a log scale, shown as a percentage (so that its ETA tracks the iterations
// still needed at the rate seen so far). Private to solver/src.
#pragma once

#include "lightwell/progress.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

namespace lw {

using Clock = std::chrono::steady_clock;
inline double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

class ConvergenceProgress {
public:
  ConvergenceProgress(const std::string &stage, double first, double target)
      : progress_(stage, 1000), log_first_(std::log(std::max(first, 1e-300))),
        log_target_(std::log(std::max(target, 1e-300))) {}
  void update(double residual) {
    if (!(log_first_ > log_target_)) return;
    const double frac = (log_first_ - std::log(std::max(residual, 1e-300))) / (log_first_ - log_target_);
    const std::size_t want = std::size_t(std::clamp(frac, 0.0, 1.0) * 1000);
    if (want > shown_) progress_.add(want - shown_), shown_ = want;
  }

private:
  Progress progress_;
  double log_first_, log_target_;
  std::size_t shown_ = 0;
};

}  // namespace lw
