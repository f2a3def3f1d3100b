#pragma once
// The DQN learner with full-state-sequence replay (FSSR): every sampled sequence is re-encoded by the
// current online network and by the target network at each update (docs/architecture.md).
//
// It trains the P members of a population network at once (P = 1: a single run): the loss is each
// member's own batch mean, and their sum is differentiated, which gives every member exactly its
// own gradient since members share no parameter; each member's gradient is clipped by its own global
// norm and grad_clip; one AdamW over the member-major buffer is P optimizers (flat_optimizer.h).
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

/// What one gradient step produced for one member.
struct UpdateStats {
  double loss = 0.0;             ///< IS-weighted mean Huber loss
  double grad_norm = 0.0;        ///< global grad norm before clipping
  double mean_q = 0.0;
  std::vector<double> abs_td;    ///< |q - target| per sample, for update_priorities
  /// Empty when every quantity of this member was finite; else the first non-finite one ("Q-values",
  /// "TD targets", "TD loss", "gradient norm", "priorities").
  std::string non_finite;
};

/// The numbers the host needs from one step, one UpdateStats per member, checked for finiteness
/// (UpdateStats::non_finite). With `one_device_copy` (the CUDA path) they come over in one copy, a
/// single sync; else they are read in place (CPU tensors). Both give the same bits; public for the
/// test that says so.
std::vector<UpdateStats> summarize_update(const UpdateTensors& t, bool one_device_copy);

class Learner {
 public:
  /// `grad_clips`: each member's grad_clip (0 = none), one per member of `online` and `target`, which
  /// must have the same member count. With `cuda_graph` (run.cuda_graph; device must be CUDA) each
  /// update's forward and backward replay from a CUDA graph (graphed_update.h); the results are those
  /// of the eager update.
  Learner(const AgentConfig& cfg, std::vector<double> grad_clips, models::QNetwork online, models::QNetwork target,
          torch::Device device, bool cuda_graph = false);
  /// One member with cfg.grad_clip.
  Learner(const AgentConfig& cfg, models::QNetwork online, models::QNetwork target, torch::Device device,
          bool cuda_graph = false);
  ~Learner();
  /// One update of every member on batch (P, B, ...): Huber(q - target) weighted by batch.weights,
  /// per-member grad-norm clipping, optimizer step. A member whose numbers are not all finite is
  /// named in its UpdateStats::non_finite; its slice of the step is then meaningless and the caller
  /// stops it (the others are unaffected: they share no parameter with it). When every member is
  /// non-finite the step is not taken at all, so a single run's weights never see the fault.
  std::vector<UpdateStats> update(const replay::Batch& batch);
  /// target <- online (tau = 1) or Polyak with tau.
  void sync_target();
  /// How many times the update's CUDA graph was captured (0 without run.cuda_graph).
  int64_t graph_captures() const;
  FlatAdam& optimizer() { return *optimizer_; }
  int64_t members() const { return static_cast<int64_t>(grad_clips_.size()); }
  models::QNetwork& online() { return online_; }
  models::QNetwork& target() { return target_; }

 private:
  AgentConfig cfg_;
  std::vector<double> grad_clips_;
  models::QNetwork online_, target_;
  torch::Device device_;
  std::unique_ptr<FlatAdam> optimizer_;
  std::unique_ptr<GraphedUpdate> graphed_;
  torch::Tensor clip_limits_;  ///< (P) float64 on the device

  /// The update's forward, loss, backward and clipping, from zero gradients; no host sync.
  UpdateTensors forward_backward(const replay::Batch& b);
};

}  // namespace mdqn::core
