// Uniform and proportional prioritized samplers (see sampler.h).
#include "replay/sampler.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mdqn::replay {

UniformSampler::UniformSampler(int64_t capacity) : ready_(static_cast<size_t>(capacity), 0) {}

void UniformSampler::set_ready(int64_t slot) {
  if (!ready_[slot]) ++count_;
  ready_[slot] = 1;
  high_ = std::max(high_, slot + 1);
}

void UniformSampler::clear(int64_t slot) {
  if (ready_[slot]) --count_;
  ready_[slot] = 0;
}

void UniformSampler::sample(int64_t k, double, Rng& rng, int64_t* slots, float* weights) {
  // Rejection over [0, high_): at most n_step - 1 slots in that range are pending, so this ends fast.
  for (int64_t j = 0; j < k; ++j) {
    int64_t s;
    do s = static_cast<int64_t>(rng.below(static_cast<uint64_t>(high_)));
    while (!ready_[s]);
    slots[j] = s;
    weights[j] = 1.f;
  }
}

void UniformSampler::save(BinaryWriter& w) const {
  w.pod(count_);
  w.pod(high_);
  w.vec(ready_);
}

void UniformSampler::load(BinaryReader& r) {
  count_ = r.pod<int64_t>("uniform sampler count");
  high_ = r.pod<int64_t>("uniform sampler range");
  ready_ = r.vec<uint8_t>("uniform sampler flags", static_cast<int64_t>(ready_.size()));
}

PrioritizedSampler::PrioritizedSampler(int64_t capacity, const PrioritizedOptions& o) : opt_(o), tree_(capacity) {
  if (o.global_max) min_ = std::make_unique<MinTree>(capacity);
}

void PrioritizedSampler::set_leaf(int64_t slot, double value) {
  const bool was = tree_.get(slot) > 0.0;
  tree_.set(slot, value);
  if (min_) min_->set(slot, value > 0.0 ? value : std::numeric_limits<double>::infinity());
  count_ += (value > 0.0) - static_cast<int64_t>(was);
}

void PrioritizedSampler::set_ready(int64_t slot) { set_leaf(slot, std::pow(max_priority_, opt_.alpha)); }

void PrioritizedSampler::clear(int64_t slot) { set_leaf(slot, 0.0); }

void PrioritizedSampler::sample(int64_t k, double beta, Rng& rng, int64_t* slots, float* weights) {
  tree_.sample_stratified(k, rng, slots);
  // w_i / w_max = (P(i) / P_min)^-beta: the size N and the total cancel. The largest weight belongs
  // to the smallest priority, of the batch or (global_max) of the whole memory.
  double min_leaf = std::numeric_limits<double>::infinity();
  if (min_) {
    min_leaf = min_->min();
  } else {
    for (int64_t j = 0; j < k; ++j) min_leaf = std::min(min_leaf, tree_.get(slots[j]));
  }
  for (int64_t j = 0; j < k; ++j) weights[j] = static_cast<float>(std::pow(tree_.get(slots[j]) / min_leaf, -beta));
}

void PrioritizedSampler::update(const std::vector<int64_t>& slots, const std::vector<double>& abs_td) {
  for (size_t j = 0; j < slots.size(); ++j) {
    const double td = opt_.clip_td ? std::min(abs_td[j], 1.0) : abs_td[j];
    const double p = td + opt_.eps;
    max_priority_ = std::max(max_priority_, p);
    set_leaf(slots[j], std::pow(p, opt_.alpha));
  }
}

void PrioritizedSampler::save(BinaryWriter& w) const {
  std::vector<double> leaves(static_cast<size_t>(tree_.capacity()));
  for (int64_t i = 0; i < tree_.capacity(); ++i) leaves[i] = tree_.get(i);
  w.pod(max_priority_);
  w.vec(leaves);
}

void PrioritizedSampler::load(BinaryReader& r) {
  const double max_p = r.pod<double>("max priority");
  const auto leaves = r.vec<double>("priorities", tree_.capacity());
  for (double v : leaves)
    if (!std::isfinite(v) || v < 0.0)
      throw std::runtime_error("replay checkpoint " + r.path() + ": corrupt priorities");
  for (int64_t i = 0; i < tree_.capacity(); ++i) set_leaf(i, leaves[i]);
  max_priority_ = max_p;
}

size_t PrioritizedSampler::resident_bytes() const {
  return tree_.resident_bytes() + (min_ ? min_->resident_bytes() : 0);
}

}  // namespace mdqn::replay
