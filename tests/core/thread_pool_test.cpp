// ThreadPool (engine/core/thread_pool.h): every index is visited exactly
// once, by some worker in [0, threads), however the work is split and
// however often the pool is used; a per-worker sum adds up.
#include <gtest/gtest.h>

#include <atomic>
#include <vector>

#include "engine/core/thread_pool.h"

namespace cellproj {
namespace {

TEST(ThreadPool, VisitsEveryIndexOnce) {
  for (int threads : {1, 2, 3, 5}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (size_t count : {size_t(0), size_t(1), size_t(2), size_t(7), size_t(1000), size_t(100003)}) {
      std::vector<std::atomic<int>> visits(count);
      std::vector<uint64_t> sums(size_t(threads), 0);
      std::atomic<bool> workerInRange{true};
      pool.parallelFor(count, [&](size_t begin, size_t end, int worker) {
        if (worker < 0 || worker >= threads || begin > end || end > count) {
          workerInRange = false;
          return;
        }
        for (size_t k = begin; k < end; ++k) {
          visits[k].fetch_add(1);
          sums[size_t(worker)] += k;
        }
      });
      EXPECT_TRUE(workerInRange) << threads << " threads, " << count;
      size_t once = 0;
      for (const auto& v : visits) once += v.load() == 1;
      EXPECT_EQ(once, count) << threads << " threads, " << count;
      uint64_t total = 0;
      for (uint64_t s : sums) total += s;
      EXPECT_EQ(total, count == 0 ? 0 : uint64_t(count) * (count - 1) / 2) << threads << " threads, " << count;
    }
  }
}

TEST(ThreadPool, RunsOnSeveralThreadsAndManyTimes) {
  // A pool of 2 hands work to its worker (worker 1 takes some range of a
  // long enough loop), and stays usable over many calls.
  ThreadPool pool(2);
  int workerOneCalls = 0;
  for (int call = 0; call < 2000; ++call) {
    std::atomic<int> ones{0};
    std::atomic<size_t> visited{0};
    pool.parallelFor(4096, [&](size_t begin, size_t end, int worker) {
      // Long enough that the caller does not take every range before the
      // worker wakes.
      volatile double sink = 0;
      for (size_t k = begin; k < end; ++k)
        for (int r = 0; r < 50; ++r) sink = sink + double(k * r);
      visited += end - begin;
      ones += worker == 1;
    });
    ASSERT_EQ(visited.load(), 4096u);
    workerOneCalls += ones.load() > 0;
  }
  EXPECT_GT(workerOneCalls, 0);
}

TEST(ThreadPool, ClampsToOneThread) {
  ThreadPool pool(0);
  EXPECT_EQ(pool.threads(), 1);
  size_t visited = 0;
  pool.parallelFor(10, [&](size_t begin, size_t end, int worker) {
    EXPECT_EQ(worker, 0);
    visited += end - begin;
  });
  EXPECT_EQ(visited, 10u);
}

}  // namespace
}  // namespace cellproj
