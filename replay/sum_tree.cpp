// Blocked sum tree over float32 leaves with double sums (see sum_tree.h).
#include "replay/sum_tree.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace mdqn::replay {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

int64_t round_up_pow2(int64_t n) {
  int64_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

void check_value(int64_t i, double p) {
  if (!std::isfinite(p) || p < 0.0 || p > static_cast<double>(FLT_MAX))
    throw std::invalid_argument("SumTree::set: priority must be finite and >= 0 (and <= FLT_MAX: float32 leaves), got " +
                                std::to_string(p) + " at index " + std::to_string(i));
}

}  // namespace

SumTree::SumTree(int64_t capacity, bool track_min) : capacity_(capacity), base_(0) {
  if (capacity < 1)
    throw std::invalid_argument("SumTree: capacity must be >= 1, got " + std::to_string(capacity));
  base_ = round_up_pow2((capacity + kBlock - 1) / kBlock);
  leaves_.assign(static_cast<size_t>(capacity), 0.f);
  nodes_.assign(static_cast<size_t>(2 * base_), 0.0);
  if (track_min) min_nodes_.assign(static_cast<size_t>(2 * base_), kInf);
}

void SumTree::refresh_block(int64_t block) {
  // Recomputed from the leaves (never incremented), so no error accumulates over updates. Four
  // independent accumulators: one dependent chain of 64 adds was the bulk of an update.
  const int64_t lo = block * kBlock, hi = std::min(capacity_, lo + kBlock);
  double acc[4] = {0.0, 0.0, 0.0, 0.0};
  int64_t i = lo;
  for (; i + 4 <= hi; i += 4)
    for (int l = 0; l < 4; ++l) acc[l] += static_cast<double>(leaves_[i + l]);
  for (; i < hi; ++i) acc[0] += static_cast<double>(leaves_[i]);
  int64_t node = base_ + block;
  nodes_[node] = (acc[0] + acc[1]) + (acc[2] + acc[3]);
  for (node >>= 1; node >= 1; node >>= 1) nodes_[node] = nodes_[2 * node] + nodes_[2 * node + 1];
  if (min_nodes_.empty()) return;
  float mn = kInf;
  for (i = lo; i < hi; ++i)
    if (leaves_[i] > 0.f) mn = std::min(mn, leaves_[i]);
  node = base_ + block;
  min_nodes_[node] = mn;
  for (node >>= 1; node >= 1; node >>= 1) min_nodes_[node] = std::min(min_nodes_[2 * node], min_nodes_[2 * node + 1]);
}

void SumTree::set(int64_t i, double p) {
  if (i < 0 || i >= capacity_)
    throw std::invalid_argument("SumTree::set: index must be in [0, " + std::to_string(capacity_) + "), got " +
                                std::to_string(i));
  check_value(i, p);
  leaves_[i] = static_cast<float>(p);
  refresh_block(i / kBlock);
}

double SumTree::get(int64_t i) const {
  if (i < 0 || i >= capacity_)
    throw std::invalid_argument("SumTree::get: index must be in [0, " + std::to_string(capacity_) + "), got " +
                                std::to_string(i));
  return static_cast<double>(leaves_[i]);
}

void SumTree::assign(const std::vector<float>& leaves) {
  if (static_cast<int64_t>(leaves.size()) != capacity_)
    throw std::invalid_argument("SumTree::assign: expected " + std::to_string(capacity_) + " leaves, got " +
                                std::to_string(leaves.size()));
  for (size_t i = 0; i < leaves.size(); ++i) check_value(static_cast<int64_t>(i), leaves[i]);
  leaves_ = leaves;
  const int64_t blocks = (capacity_ + kBlock - 1) / kBlock;
  for (int64_t b = 0; b < blocks; ++b) refresh_block(b);
}

double SumTree::min_positive() const {
  if (min_nodes_.empty()) throw std::logic_error("SumTree::min_positive: the tree was built without track_min");
  return static_cast<double>(min_nodes_[1]);
}

int64_t SumTree::find(double u) const {
  const double total = nodes_[1];
  if (!(total > 0.0)) throw std::logic_error("SumTree::find: the tree is empty (total priority is 0)");
  if (!(u >= 0.0)) u = 0.0;
  if (u >= total) u = std::nextafter(total, 0.0);
  int64_t node = 1;
  while (node < base_) {
    const int64_t left = 2 * node;
    const double left_sum = nodes_[left];
    // Rounding can leave u just past the left sum while the right subtree is empty (or the
    // reverse); never descend into a zero subtree, so a zero leaf is never returned.
    if ((u < left_sum && left_sum > 0.0) || nodes_[left + 1] <= 0.0) {
      node = left;
    } else {
      u -= left_sum;
      node = left + 1;
    }
  }
  // Scan the block in groups of 8 (a group sum has a short dependency chain), then the group's
  // leaves. Rounding can carry u past the last leaf reached: the last positive leaf seen is the
  // answer then (u >= acc holds throughout, so an entered group has a positive leaf).
  constexpr int64_t kGroup = 8;
  const int64_t lo = (node - base_) * kBlock, hi = std::min(capacity_, lo + kBlock);
  double acc = 0.0;
  int64_t last_positive = -1;
  for (int64_t g = lo; g < hi; g += kGroup) {
    const int64_t end = std::min(hi, g + kGroup);
    double group = 0.0;
    if (end - g == kGroup) {
      const float* x = &leaves_[g];
      group = ((double(x[0]) + double(x[1])) + (double(x[2]) + double(x[3]))) +
              ((double(x[4]) + double(x[5])) + (double(x[6]) + double(x[7])));
    } else {
      for (int64_t i = g; i < end; ++i) group += static_cast<double>(leaves_[i]);
    }
    if (!(group > 0.0)) continue;
    if (u < acc + group) {
      for (int64_t i = g; i < end; ++i) {
        if (leaves_[i] <= 0.f) continue;
        acc += static_cast<double>(leaves_[i]);
        last_positive = i;
        if (u < acc) return i;
      }
      return last_positive;
    }
    acc += group;
    for (int64_t i = end - 1; i >= g; --i)
      if (leaves_[i] > 0.f) {
        last_positive = i;
        break;
      }
  }
  return last_positive >= 0 ? last_positive : lo;
}

void SumTree::sample_stratified(int64_t k, Rng& rng, int64_t* out) const {
  const double total = nodes_[1];
  if (!(total > 0.0)) throw std::logic_error("SumTree::sample_stratified: the tree is empty (total priority is 0)");
  const double segment = total / static_cast<double>(k);
  for (int64_t j = 0; j < k; ++j) out[j] = find((static_cast<double>(j) + rng.uniform01()) * segment);
}

}  // namespace mdqn::replay
