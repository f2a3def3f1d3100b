#pragma once
// Adam / AdamW over ONE flat buffer: the network's parameters and their gradients become views of
// two contiguous tensors, so zeroing the gradients, the global gradient norm, clipping and the
// optimizer step are a handful of tensor ops per update instead of a dozen per parameter tensor.
// At RL sizes (1e5 parameters, one update per env step) LibTorch's per-op dispatch is a large share
// of the update (about 18% of a Mamba update in a perf profile), and the usual
// per-parameter loops pay it a dozen times per tensor.
//
// The step applies exactly torch::optim::Adam / AdamW's element-wise formulas in the same order
// (decoupled decay, bias corrections, amsgrad), so parameters follow the same trajectory; only the
// gradient norm is summed in one pass over all gradients instead of as a norm of per-tensor norms.
//
// A population network (models/population_layers.h) has P members on every parameter's leading
// axis. The buffers are then member-major, (P, M) for M parameters per member, so each member's
// gradient norm and clip is one reduction and one multiply over its row, and the element-wise Adam
// step over all rows is exactly P optimizers.
#include <torch/torch.h>

#include <cstdint>
#include <vector>

namespace mdqn::core {

struct FlatAdamOptions {
  double lr = 1e-3;
  double beta1 = 0.9, beta2 = 0.999;
  double eps = 1e-8;
  double weight_decay = 0.0;
  bool decoupled_weight_decay = true;  ///< true = AdamW, false = Adam (L2 added to the gradient)
  bool amsgrad = false;
};

class FlatAdam : public torch::optim::Optimizer {
 public:
  /// Re-homes `params` (all of one dtype and device) into a flat buffer, keeping their values. With
  /// members > 1 every parameter's leading dimension must be `members`.
  FlatAdam(std::vector<torch::Tensor> params, const FlatAdamOptions& options, int64_t members = 1);

  /// Sets every gradient to zero (one fill); gradients stay views of the flat gradient buffer.
  void zero_flat_grad();
  /// Global L2 norm of all gradients of a one-member optimizer; if `max_norm` > 0, scales them by
  /// max_norm / (norm + 1e-6) when that is below 1 (torch::nn::utils::clip_grad_norm_'s rule).
  /// Returns the norm before clipping.
  double clip_grad_norm(double max_norm);
  /// The same clipping per member without a host sync (so a CUDA graph can hold it): member p's
  /// gradients are scaled by min(1, max_norms[p] / (norm_p + 1e-6)), the factor computed in float64
  /// on the device and applied in the gradients' dtype, which gives clip_grad_norm's bits (a factor
  /// of 1 leaves them unchanged; max_norms[p] = inf disables member p's clipping). `max_norms`: (P)
  /// float64 on the gradients' device (clip_limits makes it). Returns the (P) norms before clipping.
  torch::Tensor clip_grad_norms_on_device(const torch::Tensor& max_norms);
  /// (P) float64 limits for clip_grad_norms_on_device from per-member grad_clip values (0 = no clip).
  torch::Tensor clip_limits(const std::vector<double>& grad_clips) const;
  /// One-member form of clip_grad_norms_on_device: a 0-dim norm.
  torch::Tensor clip_grad_norm_on_device(double max_norm);

  torch::Tensor step(LossClosure closure = nullptr) override;
  void save(torch::serialize::OutputArchive& archive) const override;
  void load(torch::serialize::InputArchive& archive) override;
  /// One member's state, in the format of a one-member optimizer's save(): what a run of a
  /// population keeps in its own checkpoint. load_member() reads such a file into member `member`.
  void save_member(torch::serialize::OutputArchive& archive, int64_t member) const;
  void load_member(torch::serialize::InputArchive& archive, int64_t member);

  int64_t steps_taken() const { return step_; }
  /// Parameters per member.
  int64_t numel() const { return flat_param_.numel() / members_; }
  int64_t members() const { return members_; }

 private:
  /// Re-attaches parameters or gradients that something replaced (torch::load sets new storage
  /// into a parameter; autograd may hand over a fresh gradient tensor), copying their values in.
  void rebind();

  /// Reads and checks a one-member state (load, load_member).
  void read_state(torch::serialize::InputArchive& archive, torch::Tensor& step, torch::Tensor& m, torch::Tensor& v,
                  torch::Tensor& vmax) const;
  /// Member-major (P, M) view of a flat buffer.
  torch::Tensor rows(const torch::Tensor& flat) const { return flat.view({members_, -1}); }
  /// The (P) L2 norms of the members' gradients.
  torch::Tensor member_norms();

  FlatAdamOptions opt_;
  int64_t members_;
  std::vector<torch::Tensor> params_;
  std::vector<int64_t> offsets_;
  torch::Tensor flat_param_, flat_grad_, exp_avg_, exp_avg_sq_, max_exp_avg_sq_;
  int64_t step_ = 0;
};

}  // namespace mdqn::core
