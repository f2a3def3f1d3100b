#include "core/greedy_actor.h"

#include <cstring>
#include <stdexcept>
#include <string>

namespace mdqn::core {

namespace {
std::vector<const void*> parameter_addresses(const models::QNetwork& net) {
  std::vector<const void*> a;
  for (const auto& p : net->parameters()) a.push_back(p.data_ptr());
  return a;
}
}  // namespace

GreedyActor::GreedyActor(models::QNetwork net, torch::Device device, bool cuda_graph)
    : net_(std::move(net)), device_(device), use_graph_(cuda_graph) {
  if (use_graph_ && !device_.is_cuda())
    throw std::invalid_argument("GreedyActor: a CUDA graph needs a CUDA device, got " + device_.str());
  std::vector<int64_t> shape{net_->members(), 1, net_->sequence_length()};
  shape.insert(shape.end(), net_->obs_shape().begin(), net_->obs_shape().end());
  window_floats_ = 1;
  for (size_t i = 2; i < shape.size(); ++i) window_floats_ *= shape[i];
  host_in_ = torch::empty(shape, torch::TensorOptions().dtype(torch::kFloat32).pinned_memory(device_.is_cuda()));
  if (device_.is_cuda()) {
    device_in_ = torch::empty(shape, torch::TensorOptions().dtype(torch::kFloat32).device(device_));
    host_out_ = torch::empty({net_->members()}, torch::TensorOptions().dtype(torch::kInt64).pinned_memory(true));
  }
}

void GreedyActor::forward() {
  torch::InferenceMode no_autograd;  // no grad and no version counters: nothing here is trained
  const torch::Tensor& in = device_.is_cuda() ? device_in_ : host_in_;
  device_out_ = net_->forward(in).argmax(-1).view({-1});
}

std::vector<int64_t> GreedyActor::act(const std::vector<const std::vector<float>*>& windows) {
  const int64_t P = net_->members();
  if (static_cast<int64_t>(windows.size()) != P)
    throw std::invalid_argument("GreedyActor::act: " + std::to_string(windows.size()) + " windows for " +
                                std::to_string(P) + " members");
  float* dst = host_in_.data_ptr<float>();
  for (int64_t m = 0; m < P; ++m) {
    const std::vector<float>& w = *windows[static_cast<size_t>(m)];
    if (static_cast<int64_t>(w.size()) != window_floats_)
      throw std::invalid_argument("GreedyActor::act: member " + std::to_string(m) + "'s window has " +
                                  std::to_string(w.size()) + " floats, expected " + std::to_string(window_floats_));
    std::memcpy(dst + m * window_floats_, w.data(), w.size() * sizeof(float));
  }
  if (device_.is_cuda()) {
    device_in_.copy_(host_in_, /*non_blocking=*/true);
    // A graph replays the mode (dropout or not) and the parameter addresses it was captured with.
    if (use_graph_ && (!graph_ || params_at_ != parameter_addresses(net_) || was_training_ != net_->is_training())) {
      graph_ = std::make_unique<CapturedGraph>();
      graph_->capture([this] { forward(); }, [this] { forward(); });
      params_at_ = parameter_addresses(net_);
      was_training_ = net_->is_training();
    }
    if (use_graph_) graph_->replay();
    else forward();
    host_out_.copy_(device_out_);  // synchronous: the actions are needed now
  } else {
    forward();
  }
  const torch::Tensor& out = device_.is_cuda() ? host_out_ : device_out_;
  const int64_t* a = out.data_ptr<int64_t>();
  return std::vector<int64_t>(a, a + P);
}

}  // namespace mdqn::core
