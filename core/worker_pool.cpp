#include "core/worker_pool.h"

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace mdqn::core {

struct WorkerPool::Impl {
  std::vector<std::thread> workers;
  std::mutex mu;
  std::condition_variable wake, done;
  // The current job: its items, the next unclaimed one, and how many threads still work on it.
  const std::function<void(int64_t)>* job = nullptr;
  int64_t items = 0;
  std::atomic<int64_t> next{0};
  int busy = 0;
  uint64_t generation = 0;
  bool stop = false;
  std::exception_ptr error;

  // Claims and runs items until none are left; records the first exception.
  void drain(const std::function<void(int64_t)>& f) {
    for (int64_t i; (i = next.fetch_add(1)) < items;) {
      try {
        f(i);
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
      }
    }
  }

  void work() {
    uint64_t seen = 0;
    for (;;) {
      const std::function<void(int64_t)>* f;
      {
        std::unique_lock<std::mutex> lock(mu);
        wake.wait(lock, [&] { return stop || generation != seen; });
        if (stop) return;
        seen = generation;
        f = job;
        if (!f) continue;  // woke after that job was already finished by the others
        ++busy;
      }
      drain(*f);
      {
        const std::lock_guard<std::mutex> lock(mu);
        if (--busy == 0) done.notify_one();
      }
    }
  }
};

WorkerPool::WorkerPool(int threads) : impl_(std::make_unique<Impl>()) {
  for (int i = 1; i < std::max(1, threads); ++i) impl_->workers.emplace_back([this] { impl_->work(); });
}

WorkerPool::~WorkerPool() {
  {
    const std::lock_guard<std::mutex> lock(impl_->mu);
    impl_->stop = true;
  }
  impl_->wake.notify_all();
  for (std::thread& t : impl_->workers) t.join();
}

int WorkerPool::threads() const { return static_cast<int>(impl_->workers.size()) + 1; }

void WorkerPool::run(int64_t n, const std::function<void(int64_t)>& f) {
  if (n <= 0) return;
  Impl& m = *impl_;
  if (m.workers.empty() || n == 1) {  // nothing to share: no hand-over cost
    for (int64_t i = 0; i < n; ++i) f(i);
    return;
  }
  {
    const std::lock_guard<std::mutex> lock(m.mu);
    m.job = &f;
    m.items = n;
    m.next.store(0);
    m.error = nullptr;
    ++m.generation;
  }
  m.wake.notify_all();
  m.drain(f);
  std::exception_ptr error;
  {
    std::unique_lock<std::mutex> lock(m.mu);
    // Every worker that took this job has finished it; one that wakes only now finds no item left.
    m.done.wait(lock, [&] { return m.busy == 0 && m.next.load() >= m.items; });
    m.job = nullptr;
    error = m.error;
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace mdqn::core
