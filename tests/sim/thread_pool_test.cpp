// The worker pool: every index runs exactly once, in chunks inside [0, n), whatever the thread
// count, and a pool runs loop after loop (the simulator calls it twice per tick).
#include "uvswarm/sim/thread_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <vector>

namespace uvswarm::sim {
namespace {

TEST(ThreadPool, EveryIndexRunsOnceInChunksInsideTheRange) {
  for (int threads : {1, 2, 4}) {
    ThreadPool pool(threads);
    for (int n : {0, 1, 2, 9, 100, 1001}) {
      std::vector<std::atomic<int>> visits(static_cast<std::size_t>(n));
      std::atomic<int> bad_chunks{0};
      pool.parallel_for(n, [&](int b, int e) {
        if (b < 0 || e > n || b >= e) ++bad_chunks;
        for (int i = b; i < e; ++i) ++visits[static_cast<std::size_t>(i)];
      });
      EXPECT_EQ(bad_chunks.load(), 0) << threads << " threads, n " << n;
      for (int i = 0; i < n; ++i) ASSERT_EQ(visits[static_cast<std::size_t>(i)].load(), 1) << threads << " threads, n " << n << ", i " << i;
    }
  }
}

TEST(ThreadPool, RunsTickAfterTickWithoutLosingAChunk) {
  ThreadPool pool(2);
  std::vector<int> visits(9, 0);  // Each index is one thread's at a time: no atomics needed.
  for (int tick = 0; tick < 2000; ++tick)
    pool.parallel_for(9, [&](int b, int e) {
      for (int i = b; i < e; ++i) ++visits[static_cast<std::size_t>(i)];
    });
  for (int v : visits) EXPECT_EQ(v, 2000);
}

}  // namespace
}  // namespace uvswarm::sim
