#include "pdm/common/parallel.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

namespace {

TEST(WorkerPool, VisitsEveryIndexExactlyOnceForManyCalls) {
  pdm::WorkerPool pool(3);
  EXPECT_EQ(pool.threads(), 3);
  for (std::size_t n : {0u, 1u, 7u, 100u, 1001u}) {
    for (int repeat = 0; repeat < 50; ++repeat) {
      std::vector<std::atomic<int>> visits(n);
      pool.parallel_for(n, 4, [&](std::size_t i) { visits[i].fetch_add(1); });
      for (std::size_t i = 0; i < n; ++i)
        ASSERT_EQ(visits[i].load(), 1) << "n " << n << " i " << i;
    }
  }
}

TEST(WorkerPool, UsesMoreThanOneThreadWhenWorkWaits) {
  pdm::WorkerPool pool(2);
  std::atomic<int> inside{0}, most{0};
  pool.parallel_for(8, 1, [&](std::size_t) {
    const int now = ++inside;
    int seen = most.load();
    while (now > seen && !most.compare_exchange_weak(seen, now)) {
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    --inside;
  });
  EXPECT_EQ(most.load(), 2);
}

TEST(WorkerPool, RethrowsTheFirstErrorAfterAllWorkIsDone) {
  pdm::WorkerPool pool(2);
  std::atomic<int> calls{0};
  EXPECT_THROW(pool.parallel_for(50, 1,
                                 [&](std::size_t i) {
                                   ++calls;
                                   if (i == 10) throw std::runtime_error("bad item");
                                 }),
               std::runtime_error);
  EXPECT_EQ(calls.load(), 50);
  // The pool is usable after a failed call.
  std::atomic<int> again{0};
  pool.parallel_for(20, 3, [&](std::size_t) { ++again; });
  EXPECT_EQ(again.load(), 20);
}

TEST(WorkerPool, SerialFallbackAndBadThreadCount) {
  std::vector<std::size_t> order;
  pdm::parallel_for(nullptr, 5, 1, 1, [&](std::size_t i) { order.push_back(i); });
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  pdm::WorkerPool pool(2);
  order.clear();
  pdm::parallel_for(&pool, 5, 1, 32, [&](std::size_t i) { order.push_back(i); });  // below 32
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_THROW(pdm::WorkerPool(0), std::invalid_argument);
}

TEST(WorkerPool, ConcurrentCallersAreSerialised) {
  pdm::WorkerPool pool(2);
  std::atomic<long> sum{0};
  std::vector<std::thread> callers;
  for (int c = 0; c < 3; ++c)
    callers.emplace_back([&] {
      for (int r = 0; r < 20; ++r)
        pool.parallel_for(100, 8, [&](std::size_t i) { sum += static_cast<long>(i); });
    });
  for (auto& t : callers)
    t.join();
  EXPECT_EQ(sum.load(), 3L * 20L * (99L * 100L / 2L));
}

}  // namespace
