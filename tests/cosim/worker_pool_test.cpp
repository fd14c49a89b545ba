// The sweep's worker pool: every item once, stop honoured, the first error rethrown.

#include "worker_pool.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <thread>
#include <vector>

namespace skyrelay::cosim::detail {
namespace {

TEST(WorkerPool, RunsEveryItemExactlyOnceOnAnyThreadCount) {
  for (const std::size_t jobs : {1u, 2u, 7u, 100u}) {
    std::vector<std::atomic<int>> runs(53);
    PoolHooks h;
    h.item = [&](std::size_t j) { runs[j].fetch_add(1); };
    run_pool(runs.size(), jobs, h);
    for (const auto& r : runs) EXPECT_EQ(r.load(), 1) << jobs << " jobs";
  }
  PoolHooks none;
  none.item = [](std::size_t) { FAIL() << "no item to run"; };
  run_pool(0, 4, none);
}

TEST(WorkerPool, StopIsAskedBeforeEachItemAndEndsThePool) {
  std::atomic<long> asked{0};
  std::atomic<int> ran{0};
  PoolHooks h;
  h.item = [&](std::size_t) { ran.fetch_add(1); };
  h.stop = [&] { return asked.fetch_add(1) >= 5; };  // five items, then stop
  run_pool(100, 3, h);
  EXPECT_EQ(ran.load(), 5);
}

TEST(WorkerPool, AFailingItemStopsThePoolAndItsErrorIsRethrown) {
  std::atomic<int> ran{0};
  PoolHooks h;
  h.item = [&](std::size_t j) {
    ran.fetch_add(1);
    if (j == 3) throw std::runtime_error("item 3 failed");
  };
  try {
    run_pool(1000, 1, h);
    FAIL() << "expected the item's exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "item 3 failed");
  }
  EXPECT_EQ(ran.load(), 4) << "one thread: nothing after the failing item starts";
}

TEST(WorkerPool, TicksRunOnTheCallingThreadWhileItemsRun) {
  std::atomic<int> ticks{0};
  std::atomic<bool> release{false};
  PoolHooks h;
  h.item = [&](std::size_t) {
    while (!release.load()) std::this_thread::yield();
  };
  const auto caller = std::this_thread::get_id();
  h.tick = [&] {
    EXPECT_EQ(std::this_thread::get_id(), caller);
    if (ticks.fetch_add(1) >= 2) release = true;
  };
  h.tick_s = 0.001;
  run_pool(2, 2, h);
  EXPECT_GE(ticks.load(), 3);
}

}  // namespace
}  // namespace skyrelay::cosim::detail
