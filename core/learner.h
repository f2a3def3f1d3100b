#pragma once
// The DQN learner with full-state-sequence replay (FSSR): every sampled sequence is re-encoded by the
// current online network and by the target network at each update (architecture.md §2).
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "core/agent_config.h"
#include "core/flat_optimizer.h"
#include "core/graphed_update.h"
#include "models/q_network.h"
#include "replay/replay_buffer.h"

namespace mdqn::core {

/// What one gradient step produced.
struct UpdateStats {
  double loss = 0.0;             ///< IS-weighted mean Huber loss
  double grad_norm = 0.0;        ///< global grad norm before clipping
  double mean_q = 0.0;
  std::vector<double> abs_td;    ///< |q - target| per sample, for update_priorities
  /// Empty when every quantity was finite; else the first non-finite one ("Q-values", "TD targets",
  /// "TD loss", "gradient norm", "priorities"), and the optimizer step was NOT taken.
  std::string non_finite;
};

/// The numbers the host needs from one step, checked for finiteness (UpdateStats::non_finite). With
/// `one_device_copy` (the CUDA path) they come over in one copy, a single sync; else they are read in
/// place (CPU tensors). Both give the same bits; public for the test that says so.
UpdateStats summarize_update(const UpdateTensors& t, bool one_device_copy);

class Learner {
 public:
  /// With `cuda_graph` (run.cuda_graph; device must be CUDA) each update's forward and backward
  /// replay from a CUDA graph (graphed_update.h); the results are those of the eager update.
  Learner(const AgentConfig& cfg, models::QNetwork online, models::QNetwork target, torch::Device device,
          bool cuda_graph = false);
  ~Learner();
  /// One update: Huber(q - target) weighted by batch.weights, grad-norm clipping, optimizer step.
  /// A NaN/inf anywhere skips the step and names the quantity in UpdateStats::non_finite.
  UpdateStats update(const replay::Batch& batch);
  /// target <- online (tau = 1) or Polyak with tau.
  void sync_target();
  /// How many times the update's CUDA graph was captured (0 without run.cuda_graph).
  int64_t graph_captures() const;
  torch::optim::Optimizer& optimizer() { return *optimizer_; }
  models::QNetwork& online() { return online_; }
  models::QNetwork& target() { return target_; }

 private:
  AgentConfig cfg_;
  models::QNetwork online_, target_;
  torch::Device device_;
  std::unique_ptr<FlatAdam> optimizer_;
  std::unique_ptr<GraphedUpdate> graphed_;

  /// The update's forward, loss, backward and clipping, from zero gradients; no host sync.
  UpdateTensors forward_backward(const replay::Batch& b);
};

}  // namespace mdqn::core
