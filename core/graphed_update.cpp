#include "core/graphed_update.h"

#include <stdexcept>
#include <utility>

#include "core/cuda_graph.h"

namespace mdqn::core {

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

struct GraphedUpdate::Impl {
  Step step;
  std::function<void()> zero_grads;
  std::function<std::vector<torch::Tensor>()> watched;
  int64_t captures = 0;
  replay::Batch in;  // the graph's input buffers: each batch is copied in before a replay
  UpdateTensors out;
  std::vector<const void*> watched_at;  // the watched tensors' addresses at capture
  CapturedGraph graph;

  bool needs_capture(const replay::Batch& b) {
    if (!graph.captured()) return true;
    const auto now = tensors_of(b);
    const auto then = tensors_of(in);
    for (size_t i = 0; i < now.size(); ++i)
      if (!same_layout(*now[i], *then[i])) return true;
    return addresses(watched()) != watched_at;
  }

  void capture(const replay::Batch& b) {
    in = replay::Batch{};
    const auto src = tensors_of(b);
    const auto dst = tensors_of(in);
    for (size_t i = 0; i < src.size(); ++i)
      if (src[i]->defined()) *dst[i] = src[i]->clone();
    // Warm-up steps' gradients are discarded: the capture starts from zero gradients.
    graph.capture([this] { zero_grads(), (void)step(in), zero_grads(); }, [this] { out = step(in); });
    watched_at = addresses(watched());
    ++captures;
  }
};

bool GraphedUpdate::built() { return CapturedGraph::built(); }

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
  m.graph.replay();
  return m.out;
}

}  // namespace mdqn::core
