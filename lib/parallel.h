// ParallelFor: runs fn(i, thread) for i in [0, n) on `threads` std::threads.
//
// Work items are handed out in index order from an atomic counter; results must be written to
// per-index slots, so the outcome does not depend on the thread count or the schedule.  If items
// throw, the exception of the lowest index is rethrown after all threads have finished (the same
// one whatever the thread count).
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <functional>
#include <thread>
#include <vector>

namespace gaitlab {

/// Number of hardware threads (at least 1): what `threads = 0` means.
inline int HardwareThreads() { return static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

inline void ParallelFor(int n, int threads, const std::function<void(int index, int thread)>& fn) {
  if (n <= 0) return;
  if (threads <= 0) threads = HardwareThreads();
  std::vector<std::exception_ptr> errors(n);
  std::atomic<int> next{0};
  auto worker = [&](int thread) {
    for (int i = next++; i < n; i = next++) {
      try {
        fn(i, thread);
      } catch (...) {
        errors[i] = std::current_exception();
      }
    }
  };
  const int workers = std::min(threads, n);
  if (workers <= 1) {
    worker(0);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < workers; ++t) pool.emplace_back(worker, t);
    for (std::thread& th : pool) th.join();
  }
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace gaitlab
