#pragma once
// Adam / AdamW over ONE flat buffer: the network's parameters and their gradients become views of
// two contiguous tensors, so zeroing the gradients, the global gradient norm, clipping and the
// optimizer step are a handful of tensor ops per update instead of a dozen per parameter tensor.
// At RL sizes (1e5 parameters, one update per env step) LibTorch's per-op dispatch is a large share
// of the update (about 18% of a Mamba update in the profile of docs/performance.md), and the usual
// per-parameter loops pay it a dozen times per tensor.
//
// The step applies exactly torch::optim::Adam / AdamW's element-wise formulas in the same order
// (decoupled decay, bias corrections, amsgrad), so parameters follow the same trajectory; only the
// gradient norm is summed in one pass over all gradients instead of as a norm of per-tensor norms.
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
  /// Re-homes `params` (all of one dtype and device) into a flat buffer, keeping their values.
  FlatAdam(std::vector<torch::Tensor> params, const FlatAdamOptions& options);

  /// Sets every gradient to zero (one fill); gradients stay views of the flat gradient buffer.
  void zero_flat_grad();
  /// Global L2 norm of all gradients; if `max_norm` > 0, scales them by max_norm / (norm + 1e-6)
  /// when that is below 1 (torch::nn::utils::clip_grad_norm_'s rule). Returns the norm before clipping.
  double clip_grad_norm(double max_norm);
  /// The same clipping without a host sync (so a CUDA graph can hold it): the factor is
  /// min(1, max_norm / (norm + 1e-6)) computed in float64 on the device, which scales the gradients
  /// to the same bits as clip_grad_norm (a factor of 1 leaves them unchanged). Returns the norm
  /// before clipping, a 0-dim tensor on the gradients' device.
  torch::Tensor clip_grad_norm_on_device(double max_norm);

  torch::Tensor step(LossClosure closure = nullptr) override;
  void save(torch::serialize::OutputArchive& archive) const override;
  void load(torch::serialize::InputArchive& archive) override;

  int64_t steps_taken() const { return step_; }
  int64_t numel() const { return flat_param_.numel(); }

 private:
  /// Re-attaches parameters or gradients that something replaced (torch::load sets new storage
  /// into a parameter; autograd may hand over a fresh gradient tensor), copying their values in.
  void rebind();

  FlatAdamOptions opt_;
  std::vector<torch::Tensor> params_;
  std::vector<int64_t> offsets_;
  torch::Tensor flat_param_, flat_grad_, exp_avg_, exp_avg_sq_, max_exp_avg_sq_;
  int64_t step_ = 0;
};

}  // namespace mdqn::core
