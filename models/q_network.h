#pragma once
// The Q-network the DQN agent trains: shared input embedding -> temporal encoder -> Q head.
#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "models/encoder.h"
#include "models/model_config.h"
#include "models/q_head.h"

namespace mdqn::models {

/// Q(s) for a length-T observation sequence s; the encoder kind comes from cfg.encoder.
///
/// A network holds `members` population members: every parameter carries the member axis first,
/// and member p's Q-values depend only on member p's parameters and inputs (models/population_layers.h).
/// members = 1 is the single run.
class QNetworkImpl : public torch::nn::Module {
 public:
  /// obs_shape: one observation's shape ({25}, {8}, {84, 84}); sequence_length: the T the agent
  /// feeds (the transformer's positional table size; shorter sequences are accepted).
  /// Throws std::invalid_argument for an invalid config or sizes.
  QNetworkImpl(const QNetworkConfig& cfg, std::vector<int64_t> obs_shape, int64_t num_actions,
               int64_t sequence_length, int64_t members = 1);
  /// obs_seq (P, B, T, *obs_shape) float32 (uint8 allowed for pixel embeddings) -> Q (P, B, num_actions).
  /// A one-member network also takes the single-run form (B, T, *obs_shape) -> (B, num_actions).
  torch::Tensor forward(const torch::Tensor& obs_seq);
  int64_t members() const { return members_; }
  const QNetworkConfig& config() const { return cfg_; }
  int64_t num_actions() const { return num_actions_; }
  const std::vector<int64_t>& obs_shape() const { return obs_shape_; }
  int64_t sequence_length() const { return sequence_length_; }
  /// Parameters customarily kept out of weight decay: Mamba's A_log and D, biases and norm weights.
  std::vector<torch::Tensor> no_weight_decay_parameters() const;

 private:
  QNetworkConfig cfg_;
  std::vector<int64_t> obs_shape_;
  int64_t num_actions_;
  int64_t sequence_length_;
  int64_t members_;
  std::shared_ptr<EncoderImpl> encoder_;
  QHead head_{nullptr};
};
TORCH_MODULE(QNetwork);

/// A network of seeds.size() members whose member m has exactly the initial weights of the one-member
/// network built right after torch::manual_seed(seeds[m]) (the single run of that seed). Leaves the
/// global generator seeded as after the last member's build.
QNetwork make_population_network(const QNetworkConfig& cfg, const std::vector<int64_t>& obs_shape, int64_t num_actions,
                                 int64_t sequence_length, const std::vector<uint64_t>& seeds);

/// Copies member `from_member` of `from` into member `to_member` of `to`: every parameter and buffer,
/// by name (the two networks must have the same structure, member counts may differ).
/// Throws std::invalid_argument naming the first mismatch or an out-of-range member.
void copy_member(const torch::nn::Module& from, int64_t from_member, torch::nn::Module& to, int64_t to_member);

/// A one-member network (on `net`'s device) holding a copy of member `member` of `net`: what a run of
/// the population saves, exports and evaluates.
QNetwork extract_member(const QNetworkImpl& net, int64_t member);

/// to = tau * from + (1 - tau) * to over parameters and buffers (tau = 1: hard copy). Shapes must match.
/// Throws std::invalid_argument when tau is outside [0, 1] or the two modules' names / shapes differ.
void copy_parameters(const torch::nn::Module& from, torch::nn::Module& to, double tau = 1.0);

/// max |a - b| over the two modules' parameters, in order (tests and benchmarks that compare two
/// training paths). Throws std::invalid_argument when the parameter counts differ.
double max_parameter_difference(const torch::nn::Module& a, const torch::nn::Module& b);

}  // namespace mdqn::models
