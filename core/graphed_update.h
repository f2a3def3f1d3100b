#pragma once
// A learner update's forward and backward replayed from a CUDA graph (run.cuda_graph). At RL sizes
// an update is hundreds of small kernels, and their launches and the autograd engine's host work
// cost far more than the kernels themselves (docs/performance.md). One graph launch replaces them.
// The optimizer step and the host-side checks stay eager (learner.cpp).
#include <functional>
#include <memory>
#include <vector>

#include <torch/torch.h>

#include "replay/replay_buffer.h"

namespace mdqn::core {

/// What one update's forward and backward leave for the host: Q(s, a), the TD targets, q - target,
/// the IS-weighted loss and the gradient norm before clipping (gradients already clipped).
struct UpdateTensors {
  torch::Tensor q, target, td, loss, grad_norm;
};

class GraphedUpdate {
 public:
  /// Runs one forward and backward on a batch, from gradients that are zero.
  using Step = std::function<UpdateTensors(const replay::Batch&)>;
  /// Whether this build can capture CUDA graphs (its LibTorch has CUDA).
  static bool built();

  /// `zero_grads` runs eagerly before every replay. `watched` lists every tensor the step reads or
  /// writes in place that outlives it (parameters of both networks and their gradients): a graph
  /// replays fixed addresses, so it is captured again when one of them moved (a checkpoint load).
  GraphedUpdate(Step step, std::function<void()> zero_grads, std::function<std::vector<torch::Tensor>()> watched);
  ~GraphedUpdate();
  GraphedUpdate(const GraphedUpdate&) = delete;
  GraphedUpdate& operator=(const GraphedUpdate&) = delete;

  /// step(b) through the graph. The first call captures it (after two eager warm-up steps, whose
  /// gradients are discarded); so does a call whose batch differs in shape, dtype or device, or after
  /// a watched tensor moved. The returned tensors belong to the graph: read them before the next call.
  UpdateTensors run(const replay::Batch& b);
  /// How many times the graph was captured.
  int64_t captures() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mdqn::core
