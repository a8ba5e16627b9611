// A planted race, for the ThreadSanitizer build only (ctest sanitizer.tsan_finds_a_race):
// the iterations of one of lightwell's parallel loops add to one unguarded double. TSan must
// report it, naming this file; if it does not, the TSan subset checks nothing.
#include "lw_parallel.h"

#include <cstdio>
#include <vector>

int main() {
  std::vector<double> v(1 << 16, 1.0);
  double sum = 0;
  lw::par::parallel_for(std::size_t(0), v.size(), [&](std::size_t i) { sum += v[i]; });  // the race
  std::vector<double> w(v.size());
  lw::par::parallel_for(std::size_t(0), v.size(), [&](std::size_t i) { w[i] = 2 * v[i]; });  // no race
  std::printf("sum %g of %zu\n", sum, v.size());
  return 0;
}
