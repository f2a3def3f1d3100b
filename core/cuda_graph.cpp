#include "core/cuda_graph.h"

#include <stdexcept>

#ifdef MDQN_HAS_CUDA_GRAPHS
#include <ATen/cuda/CUDAContext.h>
#include <ATen/cuda/CUDAEvent.h>
#include <ATen/cuda/CUDAGraph.h>
#include <c10/cuda/CUDAGuard.h>
#endif

namespace mdqn::core {

struct CapturedGraph::Impl {
#ifdef MDQN_HAS_CUDA_GRAPHS
  std::unique_ptr<at::cuda::CUDAGraph> graph;
#endif
};

bool CapturedGraph::built() {
#ifdef MDQN_HAS_CUDA_GRAPHS
  return true;
#else
  return false;
#endif
}

CapturedGraph::CapturedGraph() : impl_(std::make_unique<Impl>()) {}
CapturedGraph::~CapturedGraph() = default;

void CapturedGraph::capture(const std::function<void()>& warmup, const std::function<void()>& body) {
#ifdef MDQN_HAS_CUDA_GRAPHS
  impl_->graph.reset();  // frees the old graph's memory pool first
  const c10::DeviceIndex dev = at::cuda::current_device();
  // The default stream cannot be captured: a side stream, ordered by events.
  at::cuda::CUDAStream caller = at::cuda::getCurrentCUDAStream(dev), side = at::cuda::getStreamFromPool(false, dev);
  at::cuda::CUDAEvent queued;
  queued.record(caller);
  queued.block(side);
  {
    const c10::cuda::CUDAStreamGuard on_side(side);
    for (int i = 0; i < 2; ++i) warmup();
    impl_->graph = std::make_unique<at::cuda::CUDAGraph>();
    impl_->graph->capture_begin();
    body();
    impl_->graph->capture_end();
  }
  at::cuda::CUDAEvent captured;
  captured.record(side);
  captured.block(caller);
#else
  (void)warmup, (void)body;
  throw std::logic_error("CapturedGraph::capture in a build without CUDA graphs");
#endif
}

void CapturedGraph::replay() {
#ifdef MDQN_HAS_CUDA_GRAPHS
  if (!impl_->graph) throw std::logic_error("CapturedGraph::replay before capture");
  impl_->graph->replay();
#else
  throw std::logic_error("CapturedGraph::replay in a build without CUDA graphs");
#endif
}

bool CapturedGraph::captured() const {
#ifdef MDQN_HAS_CUDA_GRAPHS
  return impl_->graph != nullptr;
#else
  return false;
#endif
}

}  // namespace mdqn::core
