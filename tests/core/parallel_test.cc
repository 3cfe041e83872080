#include "daasim/core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

namespace daasim {
namespace {

TEST(WorkerPoolTest, CoversRangeExactlyOnce) {
  for (int threads : {1, 2, 3, 8}) {
    WorkerPool pool(threads);
    for (int n : {0, 1, 2, 7, 1000}) {
      std::vector<std::atomic<int>> hits(n);
      for (int rep = 0; rep < 20; ++rep) {
        pool.ParallelFor(n, [&](int b, int e) {
          for (int i = b; i < e; ++i) hits[i]++;
        });
      }
      for (int i = 0; i < n; ++i) ASSERT_EQ(hits[i].load(), 20) << threads << " " << n;
    }
  }
}

TEST(WorkerPoolTest, ForEachRunsEveryItemOnceAndSharesThem) {
  for (int threads : {1, 2, 3, 8}) {
    WorkerPool pool(threads);
    for (int n : {0, 1, 2, 7, 1000}) {
      std::vector<std::atomic<int>> hits(n);
      for (int rep = 0; rep < 20; ++rep) pool.ParallelForEach(n, [&](int i) { hits[i]++; });
      for (int i = 0; i < n; ++i) ASSERT_EQ(hits[i].load(), 20) << threads << " " << n;
    }
  }
  // While one thread is stuck on item 0, the other takes all the rest (with fixed
  // chunks it would wait for the stuck thread's half, and item 0 would time out).
  WorkerPool pool(2);
  std::atomic<int> others{0};
  std::atomic<bool> released{false};
  pool.ParallelForEach(50, [&](int i) {
    if (i == 0) {
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (!released.load() && std::chrono::steady_clock::now() < deadline) {
        std::this_thread::yield();
      }
    } else if (++others == 49) {
      released = true;
    }
  });
  EXPECT_TRUE(released.load());
  EXPECT_EQ(others.load(), 49);
}

}  // namespace
}  // namespace daasim
