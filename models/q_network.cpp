// QNetwork assembly, input checks, and the target-network update.
#include "models/q_network.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>

namespace mdqn::models {

QNetworkImpl::QNetworkImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t num_actions,
                           int64_t sequence_length, int64_t members)
    : cfg_(cfg),
      obs_shape_(std::move(obs_shape)),
      num_actions_(num_actions),
      sequence_length_(sequence_length),
      members_(members) {
  if (num_actions < 1) throw std::invalid_argument("QNetwork: num_actions must be >= 1, got " + std::to_string(num_actions));
  if (members < 1) throw std::invalid_argument("QNetwork: members must be >= 1, got " + std::to_string(members));
  encoder_ = register_module("encoder", make_encoder(cfg_, obs_shape_, sequence_length_, members_));
  head_ = register_module("head", QHead(cfg_.d_model, cfg_.head_hidden, num_actions_, cfg_.dueling, members_));
}

torch::Tensor QNetworkImpl::forward(const torch::Tensor& obs_seq) {
  const int64_t obs_dims = static_cast<int64_t>(obs_shape_.size());
  if (members_ == 1 && obs_seq.dim() == obs_dims + 2 && obs_seq.sizes().slice(2) == c10::IntArrayRef(obs_shape_))
    return forward(obs_seq.unsqueeze(0)).squeeze(0);  // the single-run form (B, T, *obs)
  TORCH_CHECK(obs_seq.dim() == obs_dims + 3 && obs_seq.size(0) == members_ &&
                  obs_seq.sizes().slice(3) == c10::IntArrayRef(obs_shape_),
              "QNetwork: obs_seq must have shape (P = ", members_, ", B, T, ", c10::IntArrayRef(obs_shape_), "...)",
              members_ == 1 ? " or (B, T, ...)" : "", ", got ", obs_seq.sizes());
  return head_->forward(encoder_->forward(obs_seq));
}

std::vector<torch::Tensor> QNetworkImpl::no_weight_decay_parameters() const {
  std::vector<torch::Tensor> out;
  for (const auto& item : named_parameters(/*recurse=*/true)) {
    const std::string& k = item.key();
    const bool is_norm = k.find("norm") != std::string::npos;
    const bool is_A_log = k.size() >= 5 && k.compare(k.size() - 5, 5, "A_log") == 0;
    if (item.value().dim() <= 2 || is_norm || is_A_log)  // dim 2: a vector per member (biases, D)
      out.push_back(item.value());
  }
  return out;
}

QNetwork make_population_network(const QNetworkConfig& cfg, const std::vector<int64_t>& obs_shape, int64_t num_actions,
                                 int64_t sequence_length, const std::vector<uint64_t>& seeds) {
  if (seeds.empty()) throw std::invalid_argument("make_population_network: expected at least one seed");
  QNetwork population(cfg, obs_shape, num_actions, sequence_length, static_cast<int64_t>(seeds.size()));
  for (size_t m = 0; m < seeds.size(); ++m) {
    torch::manual_seed(seeds[m]);
    const QNetwork single(cfg, obs_shape, num_actions, sequence_length);
    copy_member(*single, 0, *population, static_cast<int64_t>(m));
  }
  return population;
}

namespace {
void copy_member_tensors(const char* what, const torch::OrderedDict<std::string, torch::Tensor>& src, int64_t from_member,
                         const torch::OrderedDict<std::string, torch::Tensor>& dst, int64_t to_member) {
  if (src.size() != dst.size())
    throw std::invalid_argument(std::string("copy_member: the networks have different ") + what + " counts: " +
                                std::to_string(src.size()) + " vs " + std::to_string(dst.size()));
  for (const auto& item : src) {
    const torch::Tensor* target = dst.find(item.key());
    if (!target) throw std::invalid_argument(std::string("copy_member: the target has no ") + what + " '" + item.key() + "'");
    const torch::Tensor& from = item.value();
    if (from.dim() < 1 || target->dim() != from.dim() || target->sizes().slice(1) != from.sizes().slice(1)) {
      std::ostringstream o;
      o << "copy_member: " << what << " '" << item.key() << "' has shape " << from.sizes() << " in the source and "
        << target->sizes() << " in the target (only the member axis may differ)";
      throw std::invalid_argument(o.str());
    }
    if (from_member < 0 || from_member >= from.size(0) || to_member < 0 || to_member >= target->size(0))
      throw std::invalid_argument("copy_member: member " + std::to_string(from_member) + " -> " +
                                  std::to_string(to_member) + " is outside the networks' " +
                                  std::to_string(from.size(0)) + " and " + std::to_string(target->size(0)) + " members");
    target->select(0, to_member).copy_(from.select(0, from_member));
  }
}
}  // namespace

void copy_member(const torch::nn::Module& from, int64_t from_member, torch::nn::Module& to, int64_t to_member) {
  torch::NoGradGuard no_grad;
  copy_member_tensors("parameter", from.named_parameters(true), from_member, to.named_parameters(true), to_member);
  copy_member_tensors("buffer", from.named_buffers(true), from_member, to.named_buffers(true), to_member);
}

QNetwork extract_member(const QNetworkImpl& net, int64_t member) {
  // Building a network draws its (overwritten) initial weights from the global generator; a run's
  // later draws from it (dropout) must not depend on how often a member was extracted.
  at::Generator gen = at::detail::getDefaultCPUGenerator();
  torch::Tensor rng_state;
  {
    std::lock_guard<std::mutex> lock(gen.mutex());
    rng_state = gen.get_state();
  }
  QNetwork one(net.config(), net.obs_shape(), net.num_actions(), net.sequence_length());
  {
    std::lock_guard<std::mutex> lock(gen.mutex());
    gen.set_state(rng_state);
  }
  const auto params = net.parameters();
  if (!params.empty()) one->to(params.front().device());
  copy_member(net, member, *one, 0);
  return one;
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
