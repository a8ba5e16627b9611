// lightwell's parallel loops: TBB's parallel_for and parallel_reduce, or, under
// ThreadSanitizer, plain threads that it can follow. Private to the libraries (the
// lightwell_parallel target, linked PRIVATE by meshing, solver and viewer), so that TBB stays
// out of every public header.
//
// TBB's scheduler lives in libtbb, which Debian builds without TSan: the hand-offs it makes
// are invisible to TSan, so every loop's data looks raced, and the races it reports inside
// TBB's own inlined headers cannot be suppressed without hiding every race in a loop body
// too (TSan matches a suppression against every frame, and a body runs below TBB's frames).
// So under TSan each loop runs on std::threads (as many as TBB would use here: the arena's
// concurrency, within a global_control limit), which take chunks of the range in turn: the
// iterations still run concurrently and unordered, so a race between two of them is
// reported, and the fork and join are pthread_create and pthread_join, which TSan sees.
// Every other build runs TBB's loops, unchanged.
#pragma once

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#if defined(__SANITIZE_THREAD__)
#define LW_PARALLEL_TSAN 1
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define LW_PARALLEL_TSAN 1
#endif
#endif

#ifdef LW_PARALLEL_TSAN
#include <tbb/global_control.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>
#endif

namespace lw::par {

#ifdef LW_PARALLEL_TSAN

namespace detail {

// The threads TBB would use here: the arena's, within a tbb::global_control limit (--threads).
inline std::size_t max_threads() {
  const std::size_t arena = std::size_t(std::max(1, tbb::this_task_arena::max_concurrency()));
  return std::max<std::size_t>(
      1, std::min(arena, tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
}

// chunk(k) for k in [0, chunks), on up to max_threads() threads (the caller one of them);
// the first exception thrown is rethrown after every thread has joined.
template <class Chunk> void run_chunks(std::size_t chunks, const Chunk &chunk) {
  const std::size_t threads = std::min(chunks, max_threads());
  std::atomic<std::size_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    try {
      for (std::size_t k; (k = next.fetch_add(1)) < chunks;) chunk(k);
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      next = chunks;
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread &t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

// Chunks of about a sixteenth of a thread's share, at least the range's grain size.
inline std::size_t chunk_size(std::size_t n, std::size_t grain) {
  return std::max<std::size_t>({grain, 1, n / (16 * max_threads())});
}

}  // namespace detail

template <class Index, class Body> void parallel_for(Index first, Index last, const Body &body) {
  if (!(first < last)) return;
  const std::size_t n = std::size_t(last - first), size = detail::chunk_size(n, 1);
  detail::run_chunks((n + size - 1) / size, [&](std::size_t k) {
    const Index b = Index(first + Index(k * size)), e = Index(first + Index(std::min(n, (k + 1) * size)));
    for (Index i = b; i < e; ++i) body(i);
  });
}

template <class T, class Body> void parallel_for(const tbb::blocked_range<T> &range, const Body &body) {
  if (range.empty()) return;
  const std::size_t n = std::size_t(range.end() - range.begin()), size = detail::chunk_size(n, range.grainsize());
  detail::run_chunks((n + size - 1) / size, [&](std::size_t k) {
    body(tbb::blocked_range<T>(T(range.begin() + T(k * size)), T(range.begin() + T(std::min(n, (k + 1) * size))),
                               range.grainsize()));
  });
}

// Each chunk reduced from the identity, then the chunks combined in order.
template <class T, class Value, class Body, class Reduction>
Value parallel_reduce(const tbb::blocked_range<T> &range, const Value &identity, const Body &body,
                      const Reduction &reduction) {
  if (range.empty()) return identity;
  const std::size_t n = std::size_t(range.end() - range.begin()), size = detail::chunk_size(n, range.grainsize());
  std::vector<Value> part((n + size - 1) / size, identity);
  detail::run_chunks(part.size(), [&](std::size_t k) {
    part[k] = body(tbb::blocked_range<T>(T(range.begin() + T(k * size)),
                                         T(range.begin() + T(std::min(n, (k + 1) * size))), range.grainsize()),
                   identity);
  });
  Value v = identity;
  for (const Value &p : part) v = reduction(v, p);
  return v;
}

#else

template <class Index, class Body> void parallel_for(Index first, Index last, const Body &body) {
  tbb::parallel_for(first, last, body);
}

template <class Range, class Body> void parallel_for(const Range &range, const Body &body) {
  tbb::parallel_for(range, body);
}

template <class Range, class Value, class Body, class Reduction>
Value parallel_reduce(const Range &range, const Value &identity, const Body &body, const Reduction &reduction) {
  return tbb::parallel_reduce(range, identity, body, reduction);
}

#endif

}  // namespace lw::par
