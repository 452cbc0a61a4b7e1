// ThreadPool (thread_budget.h): a lidar estimated side by side lends its threads back through it.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

#include "rigcal/pipeline/thread_budget.h"

using namespace rigcal;

TEST(ThreadPool, TakesAtMostWhatIsSpareAndGetsItBack) {
  ThreadPool pool(3);
  EXPECT_EQ(pool.take(2), 2);
  EXPECT_EQ(pool.take(5), 1);
  EXPECT_EQ(pool.take(1), 0);
  pool.give(3);
  EXPECT_EQ(pool.take(0), 0);
  EXPECT_EQ(pool.take(10), 3);
  EXPECT_EQ(ThreadPool(-2).take(1), 0);
}

TEST(ThreadPool, ConcurrentTakersNeverHoldMoreThanThePool) {
  constexpr int kSpare = 3;
  ThreadPool pool(kSpare);
  std::atomic<int> held{0}, most{0};
  std::vector<std::thread> takers;
  for (int t = 0; t < 8; ++t)
    takers.emplace_back([&] {
      for (int i = 0; i < 2000; ++i) {
        const int got = pool.take(2);
        const int now = held += got;
        int seen = most.load();
        while (now > seen && !most.compare_exchange_weak(seen, now)) {
        }
        held -= got;
        pool.give(got);
      }
    });
  for (std::thread& t : takers) t.join();
  EXPECT_LE(most.load(), kSpare);
  EXPECT_EQ(pool.take(kSpare + 1), kSpare);  // all of it came back
}

TEST(ThreadBudget, AnIntIsAFixedBudgetOfAtLeastOneThread) {
  const ThreadBudget fixed = 4;
  EXPECT_EQ(fixed.own, 4);
  EXPECT_EQ(fixed.pool, nullptr);
  EXPECT_EQ(ThreadBudget(0).own, 1);
  ThreadPool pool(1);
  EXPECT_EQ(ThreadBudget(2, &pool).pool, &pool);
}
