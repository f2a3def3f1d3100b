#include "core/graphed_update.h"

#include <stdexcept>
#include <utility>

#ifdef MDQN_HAS_CUDA_GRAPHS
#include <ATen/cuda/CUDAContext.h>
#include <ATen/cuda/CUDAEvent.h>
#include <ATen/cuda/CUDAGraph.h>
#include <c10/cuda/CUDAGuard.h>
#endif

namespace mdqn::core {

#ifdef MDQN_HAS_CUDA_GRAPHS
namespace {

// The batch's tensors, in one order (Batch::indices stays on the host and the step does not read it).
template <class BatchT>
auto tensors_of(BatchT& b) -> std::vector<decltype(&b.obs)> {
  return {&b.obs, &b.next_obs, &b.actions, &b.rewards, &b.bootstrap, &b.weights};
}

bool same_layout(const torch::Tensor& a, const torch::Tensor& b) {
  if (a.defined() != b.defined()) return false;
  return !a.defined() || (a.sizes() == b.sizes() && a.scalar_type() == b.scalar_type() && a.device() == b.device());
}

std::vector<const void*> addresses(const std::vector<torch::Tensor>& ts) {
  std::vector<const void*> a;
  a.reserve(ts.size());
  for (const torch::Tensor& t : ts) a.push_back(t.defined() ? t.data_ptr() : nullptr);
  return a;
}

}  // namespace
#endif

struct GraphedUpdate::Impl {
  Step step;
  std::function<void()> zero_grads;
  std::function<std::vector<torch::Tensor>()> watched;
  int64_t captures = 0;
  replay::Batch in;  // the graph's input buffers: each batch is copied in before a replay
  UpdateTensors out;
  std::vector<const void*> watched_at;  // the watched tensors' addresses at capture
#ifdef MDQN_HAS_CUDA_GRAPHS
  std::unique_ptr<at::cuda::CUDAGraph> graph;

  bool needs_capture(const replay::Batch& b) {
    if (!graph) return true;
    const auto now = tensors_of(b);
    const auto then = tensors_of(in);
    for (size_t i = 0; i < now.size(); ++i)
      if (!same_layout(*now[i], *then[i])) return true;
    return addresses(watched()) != watched_at;
  }

  void capture(const replay::Batch& b) {
    graph.reset();  // frees the old graph's memory pool first
    in = replay::Batch{};
    const auto src = tensors_of(b);
    const auto dst = tensors_of(in);
    for (size_t i = 0; i < src.size(); ++i)
      if (src[i]->defined()) *dst[i] = src[i]->clone();
    const c10::DeviceIndex dev = in.obs.device().index();
    // Captured on a side stream (the default stream cannot be captured), ordered after the work
    // already queued and before the work that follows.
    at::cuda::CUDAStream caller = at::cuda::getCurrentCUDAStream(dev), side = at::cuda::getStreamFromPool(false, dev);
    at::cuda::CUDAEvent queued;
    queued.record(caller);
    queued.block(side);
    {
      const c10::cuda::CUDAStreamGuard on_side(side);
      // Eager warm-up steps: lazy initialisation (cuBLAS / cuDNN handles and workspaces, autograd's
      // gradient buffers) must not happen inside the capture.
      for (int i = 0; i < 2; ++i) zero_grads(), (void)step(in);
      zero_grads();
      graph = std::make_unique<at::cuda::CUDAGraph>();
      graph->capture_begin();
      out = step(in);
      graph->capture_end();
    }
    at::cuda::CUDAEvent captured;
    captured.record(side);
    captured.block(caller);
    watched_at = addresses(watched());
    ++captures;
  }
#endif
};

bool GraphedUpdate::built() {
#ifdef MDQN_HAS_CUDA_GRAPHS
  return true;
#else
  return false;
#endif
}

GraphedUpdate::GraphedUpdate(Step step, std::function<void()> zero_grads,
                             std::function<std::vector<torch::Tensor>()> watched)
    : impl_(std::make_unique<Impl>()) {
  if (!built())
    throw std::invalid_argument("run.cuda_graph: this build's LibTorch has no CUDA, so it cannot capture CUDA graphs");
  impl_->step = std::move(step);
  impl_->zero_grads = std::move(zero_grads);
  impl_->watched = std::move(watched);
}

GraphedUpdate::~GraphedUpdate() = default;

int64_t GraphedUpdate::captures() const { return impl_->captures; }

UpdateTensors GraphedUpdate::run(const replay::Batch& b) {
#ifdef MDQN_HAS_CUDA_GRAPHS
  Impl& m = *impl_;
  if (!b.obs.defined() || !b.obs.is_cuda())
    throw std::invalid_argument("run.cuda_graph: the batch must be on a CUDA device (run.device: cuda)");
  // Eager, before the check: zeroing also re-attaches parameters that a checkpoint load replaced.
  m.zero_grads();
  if (m.needs_capture(b)) m.capture(b);
  const auto src = tensors_of(b);
  const auto dst = tensors_of(m.in);
  for (size_t i = 0; i < src.size(); ++i)
    if (src[i]->defined()) dst[i]->copy_(*src[i], /*non_blocking=*/true);
  m.graph->replay();
  return m.out;
#else
  (void)b;
  throw std::logic_error("GraphedUpdate::run in a build without CUDA graphs");
#endif
}

}  // namespace mdqn::core
