// ParallelFor (lib/parallel.h) against its header's contract: every index runs exactly once on a
// thread id below min(threads, n), results written per index do not depend on the thread count,
// and when items throw, every other item still runs and the caller gets the exception of the
// lowest throwing index, the same one whatever the thread count.
#include "lib/parallel.h"

#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace gaitlab {
namespace {

const int kThreadCounts[] = {1, 2, 3, 8, 0};  // 0 = one per hardware thread

TEST(ParallelFor, RunsEveryIndexOnceOnAThreadBelowTheWorkerCount) {
  for (int threads : kThreadCounts) {
    const int n = 257;
    std::vector<std::atomic<int>> runs(n);
    std::vector<int> thread_of(n, -1);
    ParallelFor(n, threads, [&](int i, int thread) {
      ++runs[i];
      thread_of[i] = thread;
    });
    const int workers = std::min(threads > 0 ? threads : HardwareThreads(), n);
    for (int i = 0; i < n; ++i) {
      EXPECT_EQ(runs[i].load(), 1) << "index " << i << ", threads " << threads;
      EXPECT_GE(thread_of[i], 0);
      EXPECT_LT(thread_of[i], workers) << "index " << i << ", threads " << threads;
    }
  }
}

TEST(ParallelFor, NothingRunsForAnEmptyRange) {
  int calls = 0;
  for (int n : {0, -3}) ParallelFor(n, 4, [&](int, int) { ++calls; });
  EXPECT_EQ(calls, 0);
}

TEST(ParallelFor, PerIndexResultsDoNotDependOnTheThreadCount) {
  auto run = [](int threads) {
    std::vector<double> out(1000);
    ParallelFor(1000, threads, [&](int i, int) {
      double x = i;
      for (int k = 0; k < 50; ++k) x = std::sin(x) + 0.5 * x;  // some work, different per item
      out[i] = x;
    });
    return out;
  };
  const std::vector<double> one = run(1);
  for (int threads : kThreadCounts) EXPECT_EQ(run(threads), one) << "threads " << threads;
}

// Items 7, 40 and 41 of 64 throw (on several threads 40 may throw before 7 does): the
// caller sees item 7's exception, after every other item has run.
TEST(ParallelFor, TheLowestThrowingIndexReachesTheCallerAfterAllOtherItemsRan) {
  for (int threads : kThreadCounts) {
    const int n = 64;
    std::vector<std::atomic<int>> runs(n);
    try {
      ParallelFor(n, threads, [&](int i, int) {
        ++runs[i];
        if (i == 7 || i == 40 || i == 41) throw std::runtime_error("item " + std::to_string(i));
      });
      ADD_FAILURE() << "no exception, threads " << threads;
    } catch (const std::runtime_error& e) {
      EXPECT_EQ(std::string(e.what()), "item 7") << "threads " << threads;
    }
    for (int i = 0; i < n; ++i) EXPECT_EQ(runs[i].load(), 1) << "index " << i << ", threads " << threads;
  }
}

// The exception keeps its type (it is rethrown, not wrapped).
TEST(ParallelFor, TheExceptionKeepsItsType) {
  for (int threads : kThreadCounts)
    EXPECT_THROW(ParallelFor(5, threads, [](int i, int) {
                   if (i == 3) throw std::out_of_range("three");
                 }),
                 std::out_of_range)
        << "threads " << threads;
}

}  // namespace
}  // namespace gaitlab
