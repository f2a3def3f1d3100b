#pragma once
// A fixed set of threads for the independent per-member work of a population step: the members'
// env steps, replay sampling and priority updates. LibTorch's at::parallel_for is an OpenMP
// template that runs in parallel only inside translation units compiled with OpenMP (its own
// kernels are; this project's are not, so there it runs serially), and it would share its threads
// with LibTorch's ops; this pool is plain std::threads that sleep between steps.
#include <cstdint>
#include <functional>
#include <memory>

namespace mdqn::core {

class WorkerPool {
 public:
  /// `threads` >= 1 threads in all: the caller and threads - 1 workers.
  explicit WorkerPool(int threads);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  /// Runs f(i) for every i in [0, n) on the pool's threads and returns when all are done. Items are
  /// taken in order by whichever thread is free. The first exception thrown by f is rethrown here
  /// (the other items still run).
  void run(int64_t n, const std::function<void(int64_t)>& f);
  int threads() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mdqn::core
