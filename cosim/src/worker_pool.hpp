#pragma once
// A pool of worker threads over n items, apart from what is done with the results (the
// sweep's journal, checkpoints and progress are the caller's policy).

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace skyrelay::cosim::detail {

struct PoolHooks {
  /// Runs item j on a worker thread. An exception stops the pool (no new item starts) and
  /// is rethrown by run_pool once every thread has joined.
  std::function<void(std::size_t)> item;
  /// Called once before each item a worker would take; true: no new item starts.
  std::function<bool()> stop;
  /// Called on the calling thread every tick_s while workers run. An exception stops the
  /// pool like an item's.
  std::function<void()> tick;
  double tick_s = 0.25;
};

/// Runs hooks.item(j) for j in [0, n) on `jobs` threads (at least 1, at most n).
inline void run_pool(std::size_t n, std::size_t jobs, const PoolHooks& hooks) {
  std::mutex mu;
  std::condition_variable cv;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::size_t running = 0;
  const auto fail = [&](std::exception_ptr e) {
    std::lock_guard lock(mu);
    if (!error) error = e;
    failed = true;
  };
  const auto worker = [&] {
    for (;;) {
      if (failed.load() || (hooks.stop && hooks.stop())) break;
      const std::size_t j = next.fetch_add(1);
      if (j >= n) break;
      try {
        hooks.item(j);
      } catch (...) {
        fail(std::current_exception());
        break;
      }
    }
    std::lock_guard lock(mu);
    --running;
    cv.notify_one();
  };
  jobs = std::max<std::size_t>(1, std::min(jobs, n));
  std::vector<std::thread> threads;
  if (n > 0) {
    running = jobs;
    for (std::size_t t = 0; t < jobs; ++t) threads.emplace_back(worker);
  }
  const auto tick = [&] {
    if (!hooks.tick) return;
    try {
      hooks.tick();
    } catch (...) {
      fail(std::current_exception());
    }
  };
  for (;;) {
    {
      std::unique_lock lock(mu);
      if (running == 0) break;
      cv.wait_for(lock, std::chrono::duration<double>(hooks.tick_s));
      if (running == 0) break;
    }
    tick();
  }
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace skyrelay::cosim::detail
