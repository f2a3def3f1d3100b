// Uniform and proportional prioritized samplers (see sampler.h).
#include "replay/sampler.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mdqn::replay {

UniformSampler::UniformSampler(int64_t capacity) : bits_(static_cast<size_t>((capacity + 63) / 64), 0) {}

void UniformSampler::set_ready(int64_t slot) {
  if (!is_ready(slot)) ++count_;
  bits_[slot >> 6] |= uint64_t(1) << (slot & 63);
  high_ = std::max(high_, slot + 1);
}

void UniformSampler::clear(int64_t slot) {
  if (is_ready(slot)) --count_;
  bits_[slot >> 6] &= ~(uint64_t(1) << (slot & 63));
}

void UniformSampler::sample(int64_t k, double, Rng& rng, int64_t* slots, float* weights) {
  // Rejection over [0, high_): at most n_step - 1 slots in that range are pending, so this ends fast.
  for (int64_t j = 0; j < k; ++j) {
    int64_t s;
    do s = static_cast<int64_t>(rng.below(static_cast<uint64_t>(high_)));
    while (!is_ready(s));
    slots[j] = s;
    weights[j] = 1.f;
  }
}

void UniformSampler::save(BinaryWriter& w) const {
  w.pod(count_);
  w.pod(high_);
  w.vec(bits_);
}

void UniformSampler::load(BinaryReader& r) {
  count_ = r.pod<int64_t>("uniform sampler count");
  high_ = r.pod<int64_t>("uniform sampler range");
  bits_ = r.vec<uint64_t>("uniform sampler flags", static_cast<int64_t>(bits_.size()));
}

namespace {

// The one place a leaf value is formed: positive values stay positive and finite in float32.
double leaf_value(double v) {
  if (!(v > 0.0)) return 0.0;
  return SumTree::rounded(std::min(std::max(v, static_cast<double>(FLT_MIN)), static_cast<double>(FLT_MAX)));
}

}  // namespace

PrioritizedSampler::PrioritizedSampler(int64_t capacity, const PrioritizedOptions& o)
    : opt_(o), tree_(capacity, o.global_max) {}

void PrioritizedSampler::set_leaf(int64_t slot, double value) {
  const bool was = tree_.get(slot) > 0.0;
  const double leaf = leaf_value(value);
  tree_.set(slot, leaf);
  count_ += (leaf > 0.0) - static_cast<int64_t>(was);
}

void PrioritizedSampler::set_ready(int64_t slot) { set_leaf(slot, std::pow(max_priority_, opt_.alpha)); }

void PrioritizedSampler::clear(int64_t slot) { set_leaf(slot, 0.0); }

void PrioritizedSampler::sample(int64_t k, double beta, Rng& rng, int64_t* slots, float* weights) {
  tree_.sample_stratified(k, rng, slots);
  // w_i / w_max = (P(i) / P_min)^-beta: the size N and the total cancel. The largest weight belongs
  // to the smallest priority, of the batch or (global_max) of the whole memory.
  double min_leaf = std::numeric_limits<double>::infinity();
  if (opt_.global_max) {
    min_leaf = tree_.min_positive();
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
  w.pod(max_priority_);
  w.vec(tree_.leaves());
}

void PrioritizedSampler::load(BinaryReader& r) {
  const double max_p = r.pod<double>("max priority");
  const auto leaves = r.vec<float>("priorities", tree_.capacity());
  for (float v : leaves)
    if (!std::isfinite(v) || v < 0.f) throw std::runtime_error("replay checkpoint " + r.path() + ": corrupt priorities");
  if (!std::isfinite(max_p) || max_p <= 0.0)
    throw std::runtime_error("replay checkpoint " + r.path() + ": corrupt max priority");
  tree_.assign(leaves);
  count_ = 0;
  for (float v : leaves) count_ += v > 0.f;
  max_priority_ = max_p;
}

size_t PrioritizedSampler::resident_bytes() const { return tree_.resident_bytes(); }

}  // namespace mdqn::replay
