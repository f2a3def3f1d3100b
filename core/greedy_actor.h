#pragma once
// Greedy actions of all members of a population network at once: each member's window of the last T
// observations goes into one (P, 1, T, *obs) batch, and one forward gives every member's argmax. On
// CUDA the window batch crosses in one copy (pinned), and with a CUDA graph the forward is one launch.
#include <cstdint>
#include <memory>
#include <vector>

#include <torch/torch.h>

#include "core/cuda_graph.h"
#include "models/q_network.h"

namespace mdqn::core {

class GreedyActor {
 public:
  /// `cuda_graph` (device CUDA only) replays the forward from a graph, captured at the first act().
  GreedyActor(models::QNetwork net, torch::Device device, bool cuda_graph);
  /// windows[m]: member m's T * obs floats, oldest first (T = the network's sequence length).
  /// Returns each member's argmax action. The network's train/eval mode is left as it is.
  std::vector<int64_t> act(const std::vector<const std::vector<float>*>& windows);

 private:
  void forward();

  models::QNetwork net_;
  torch::Device device_;
  bool use_graph_;
  int64_t window_floats_;
  torch::Tensor host_in_, device_in_, device_out_, host_out_;
  std::unique_ptr<CapturedGraph> graph_;
  std::vector<const void*> params_at_;  // parameter addresses when the graph was captured
  bool was_training_ = false;
};

}  // namespace mdqn::core
