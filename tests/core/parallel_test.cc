#include "daasim/core/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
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

}  // namespace
}  // namespace daasim
