// WorkerPool: every item runs exactly once per call, on several threads, across many calls in a row
// (the hand-over between jobs is where a pool goes wrong), and an item's exception reaches the caller.
#include "core/worker_pool.h"

#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

using mdqn::core::WorkerPool;

TEST_CASE("WorkerPool: each item runs once per call, over many calls", "[core][worker_pool]") {
  for (int threads : {1, 2, 4}) {
    WorkerPool pool(threads);
    CHECK(pool.threads() == threads);
    for (int64_t n : {0, 1, 3, 17}) {
      for (int call = 0; call < 300; ++call) {
        std::vector<std::atomic<int>> hits(static_cast<size_t>(n));
        pool.run(n, [&](int64_t i) { hits[static_cast<size_t>(i)].fetch_add(1); });
        for (int64_t i = 0; i < n; ++i) REQUIRE(hits[static_cast<size_t>(i)].load() == 1);
      }
    }
  }
}

TEST_CASE("WorkerPool: the items share the threads", "[core][worker_pool]") {
  WorkerPool pool(3);
  std::mutex mu;
  std::set<std::thread::id> seen;
  std::atomic<int> arrived{0};
  // Each item waits (bounded) until all three have started, so one thread cannot take them all.
  pool.run(3, [&](int64_t) {
    {
      const std::lock_guard<std::mutex> lock(mu);
      seen.insert(std::this_thread::get_id());
    }
    arrived.fetch_add(1);
    for (int spin = 0; spin < 2000 && arrived.load() < 3; ++spin) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  });
  CHECK(seen.size() == 3);
}

TEST_CASE("WorkerPool: an item's exception is rethrown and the pool stays usable", "[core][worker_pool]") {
  WorkerPool pool(2);
  std::atomic<int> ran{0};
  CHECK_THROWS_WITH(pool.run(8,
                             [&](int64_t i) {
                               ran.fetch_add(1);
                               if (i == 5) throw std::runtime_error("item 5 failed");
                             }),
                    "item 5 failed");
  CHECK(ran.load() == 8);
  ran = 0;
  pool.run(8, [&](int64_t) { ran.fetch_add(1); });
  CHECK(ran.load() == 8);
}
