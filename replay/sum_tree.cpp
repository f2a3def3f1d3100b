// Sum and min trees over double leaves (see sum_tree.h).
#include "replay/sum_tree.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace mdqn::replay {
namespace {

int64_t round_up_pow2(int64_t n) {
  int64_t p = 1;
  while (p < n) p <<= 1;
  return p;
}

void check_capacity(const char* who, int64_t capacity) {
  if (capacity < 1)
    throw std::invalid_argument(std::string(who) + ": capacity must be >= 1, got " + std::to_string(capacity));
}

void check_index(const char* who, int64_t i, int64_t capacity) {
  if (i < 0 || i >= capacity)
    throw std::invalid_argument(std::string(who) + ": index must be in [0, " + std::to_string(capacity) + "), got " +
                                std::to_string(i));
}

}  // namespace

SumTree::SumTree(int64_t capacity) : capacity_(capacity), base_(0) {
  check_capacity("SumTree", capacity);
  base_ = round_up_pow2(capacity);
  nodes_.assign(static_cast<size_t>(2 * base_), 0.0);
}

void SumTree::set(int64_t i, double p) {
  check_index("SumTree::set", i, capacity_);
  if (!std::isfinite(p) || p < 0.0)
    throw std::invalid_argument("SumTree::set: priority must be finite and >= 0, got " + std::to_string(p) +
                                " at index " + std::to_string(i));
  int64_t node = base_ + i;
  nodes_[node] = p;
  for (node >>= 1; node >= 1; node >>= 1) nodes_[node] = nodes_[2 * node] + nodes_[2 * node + 1];
}

double SumTree::get(int64_t i) const {
  check_index("SumTree::get", i, capacity_);
  return nodes_[base_ + i];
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
  return node - base_;
}

void SumTree::sample_stratified(int64_t k, Rng& rng, int64_t* out) const {
  const double total = nodes_[1];
  if (!(total > 0.0)) throw std::logic_error("SumTree::sample_stratified: the tree is empty (total priority is 0)");
  const double segment = total / static_cast<double>(k);
  for (int64_t j = 0; j < k; ++j) out[j] = find((static_cast<double>(j) + rng.uniform01()) * segment);
}

MinTree::MinTree(int64_t capacity) : capacity_(capacity), base_(0) {
  check_capacity("MinTree", capacity);
  base_ = round_up_pow2(capacity);
  nodes_.assign(static_cast<size_t>(2 * base_), std::numeric_limits<double>::infinity());
}

void MinTree::set(int64_t i, double p) {
  check_index("MinTree::set", i, capacity_);
  if (std::isnan(p) || p < 0.0)
    throw std::invalid_argument("MinTree::set: priority must be >= 0 (or +inf), got " + std::to_string(p));
  int64_t node = base_ + i;
  nodes_[node] = p;
  for (node >>= 1; node >= 1; node >>= 1) nodes_[node] = std::fmin(nodes_[2 * node], nodes_[2 * node + 1]);
}

double MinTree::get(int64_t i) const {
  check_index("MinTree::get", i, capacity_);
  return nodes_[base_ + i];
}

}  // namespace mdqn::replay
