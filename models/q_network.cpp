// QNetwork assembly, input checks, and the target-network update.
#include "models/q_network.h"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>

namespace mdqn::models {

QNetworkImpl::QNetworkImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t num_actions,
                           int64_t sequence_length)
    : cfg_(cfg), obs_shape_(std::move(obs_shape)), num_actions_(num_actions), sequence_length_(sequence_length) {
  if (num_actions < 1) throw std::invalid_argument("QNetwork: num_actions must be >= 1, got " + std::to_string(num_actions));
  encoder_ = register_module("encoder", make_encoder(cfg_, obs_shape_, sequence_length_));
  head_ = register_module("head", QHead(cfg_.d_model, cfg_.head_hidden, num_actions_, cfg_.dueling));
}

torch::Tensor QNetworkImpl::forward(const torch::Tensor& obs_seq) {
  const size_t want = obs_shape_.size() + 2;
  TORCH_CHECK(obs_seq.dim() == static_cast<int64_t>(want) && obs_seq.sizes().slice(2) == c10::IntArrayRef(obs_shape_),
              "QNetwork: obs_seq must have shape (B, T, ", c10::IntArrayRef(obs_shape_), "...), got ", obs_seq.sizes());
  return head_->forward(encoder_->forward(obs_seq));
}

std::vector<torch::Tensor> QNetworkImpl::no_weight_decay_parameters() const {
  std::vector<torch::Tensor> out;
  for (const auto& item : named_parameters(/*recurse=*/true)) {
    const std::string& k = item.key();
    const bool is_norm = k.find("norm") != std::string::npos;
    const bool is_A_log = k.size() >= 5 && k.compare(k.size() - 5, 5, "A_log") == 0;
    if (item.value().dim() <= 1 || is_norm || is_A_log)
      out.push_back(item.value());
  }
  return out;
}

double max_parameter_difference(const torch::nn::Module& a, const torch::nn::Module& b) {
  const auto pa = a.parameters(), pb = b.parameters();
  if (pa.size() != pb.size())
    throw std::invalid_argument("max_parameter_difference: modules have " + std::to_string(pa.size()) + " and " +
                                std::to_string(pb.size()) + " parameters");
  double d = 0;
  for (size_t i = 0; i < pa.size(); ++i) d = std::max(d, (pa[i] - pb[i]).abs().max().item<double>());
  return d;
}

void copy_parameters(const torch::nn::Module& from, torch::nn::Module& to, double tau) {
  if (!(tau >= 0.0 && tau <= 1.0))
    throw std::invalid_argument("copy_parameters: tau must be in [0, 1], got " + std::to_string(tau));
  torch::NoGradGuard no_grad;
  auto blend = [tau](const char* what, const torch::OrderedDict<std::string, torch::Tensor>& src,
                     torch::OrderedDict<std::string, torch::Tensor> dst) {
    if (src.size() != dst.size())
      throw std::invalid_argument(std::string("copy_parameters: modules have different ") + what + " counts: " +
                                  std::to_string(src.size()) + " vs " + std::to_string(dst.size()));
    for (const auto& item : src) {
      torch::Tensor* target = dst.find(item.key());
      if (!target) throw std::invalid_argument(std::string("copy_parameters: target has no ") + what + " '" + item.key() + "'");
      if (target->sizes() != item.value().sizes()) {
        std::ostringstream o;
        o << "copy_parameters: " << what << " '" << item.key() << "' has shape " << item.value().sizes()
          << " in the source and " << target->sizes() << " in the target";
        throw std::invalid_argument(o.str());
      }
      if (tau == 1.0 || !target->is_floating_point())
        target->copy_(item.value());
      else
        target->mul_(1.0 - tau).add_(item.value(), tau);
    }
  };
  blend("parameter", from.named_parameters(true), to.named_parameters(true));
  blend("buffer", from.named_buffers(true), to.named_buffers(true));
}

}  // namespace mdqn::models
