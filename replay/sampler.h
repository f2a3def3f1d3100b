#pragma once
// Index samplers over the transition slots of a buffer: uniform (the no_per ablation) and proportional
// prioritized (PER over a SumTree). Both see slots only; storage lives in SequenceStore.
#include <cstdint>
#include <vector>

#include "replay/binary_io.h"
#include "replay/rng.h"
#include "replay/sum_tree.h"

namespace mdqn::replay {

class Sampler {
 public:
  virtual ~Sampler() = default;
  /// Slot holds a new sampleable transition (PER: at the running maximum priority).
  virtual void set_ready(int64_t slot) = 0;
  /// Slot is being overwritten: never sample it until set_ready again.
  virtual void clear(int64_t slot) = 0;
  virtual bool is_ready(int64_t slot) const = 0;
  /// Number of sampleable slots.
  virtual int64_t size() const = 0;
  /// Draws k slots (with replacement) into `slots` and their IS weights into `weights`.
  /// Precondition: 1 <= k, size() >= 1, beta in [0, 1].
  virtual void sample(int64_t k, double beta, Rng& rng, int64_t* slots, float* weights) = 0;
  /// New |TD errors| for sampled slots; inputs already validated (ready slots, finite, >= 0).
  virtual void update(const std::vector<int64_t>& slots, const std::vector<double>& abs_td) = 0;
  virtual void save(BinaryWriter& w) const = 0;
  virtual void load(BinaryReader& r) = 0;
  virtual size_t resident_bytes() const = 0;
};

/// Uniform with replacement over ready slots; weights are all 1 and update() is a no-op.
class UniformSampler final : public Sampler {
 public:
  explicit UniformSampler(int64_t capacity);
  void set_ready(int64_t slot) override;
  void clear(int64_t slot) override;
  bool is_ready(int64_t slot) const override { return (bits_[slot >> 6] >> (slot & 63)) & 1; }
  int64_t size() const override { return count_; }
  void sample(int64_t k, double beta, Rng& rng, int64_t* slots, float* weights) override;
  void update(const std::vector<int64_t>&, const std::vector<double>&) override {}
  void save(BinaryWriter& w) const override;
  void load(BinaryReader& r) override;
  size_t resident_bytes() const override { return bits_.capacity() * sizeof(uint64_t); }

 private:
  std::vector<uint64_t> bits_;  // one ready bit per slot (a byte per slot was 1 % of a 100-byte transition)
  int64_t count_ = 0;
  int64_t high_ = 0;  // one past the highest slot ever made ready
};

struct PrioritizedOptions {
  double alpha = 0.6;       ///< P(i) ~ p_i^alpha
  double eps = 1e-6;        ///< p = |delta| + eps
  bool clip_td = false;     ///< |delta| clipped at 1 before use
  bool global_max = false;  ///< normalise weights by the largest possible weight (min tree)
};

/// Proportional PER: leaves hold p^alpha with p = (clip? min(|delta|, 1) : |delta|) + eps. New
/// transitions enter at max_p^alpha, max_p being the largest raw p seen so far (1 initially;
/// kept in raw units so alpha is applied once). Sampling is stratified; the IS weight of slot i is
/// (size * P(i))^-beta divided by the batch maximum or by the global maximum (from the min leaf).
/// Leaves are float32 (SumTree::rounded): a positive leaf is clamped to [FLT_MIN, FLT_MAX] first, so
/// a ready slot never rounds to 0 and a huge |delta| saturates instead of failing.
class PrioritizedSampler final : public Sampler {
 public:
  PrioritizedSampler(int64_t capacity, const PrioritizedOptions& o);
  void set_ready(int64_t slot) override;
  void clear(int64_t slot) override;
  bool is_ready(int64_t slot) const override { return tree_.get(slot) > 0.0; }
  int64_t size() const override { return count_; }
  void sample(int64_t k, double beta, Rng& rng, int64_t* slots, float* weights) override;
  void update(const std::vector<int64_t>& slots, const std::vector<double>& abs_td) override;
  void save(BinaryWriter& w) const override;
  void load(BinaryReader& r) override;
  size_t resident_bytes() const override;

  /// Leaf value p^alpha of a slot (0 when not sampleable).
  double leaf(int64_t slot) const { return tree_.get(slot); }
  double total() const { return tree_.total(); }
  double max_priority() const { return max_priority_; }

 private:
  void set_leaf(int64_t slot, double value);

  PrioritizedOptions opt_;
  SumTree tree_;  // tracks its smallest positive leaf only for global_max
  double max_priority_ = 1.0;
  int64_t count_ = 0;
};

}  // namespace mdqn::replay
