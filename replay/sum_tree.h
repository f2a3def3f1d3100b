#pragma once
// Binary sum tree (and its min counterpart) over a fixed number of non-negative double leaves: O(log N)
// updates, prefix-sum search and stratified sampling for proportional PER (Schaul et al. 2016, specs §D.2).
#include <cstdint>
#include <limits>
#include <vector>

#include "replay/rng.h"

namespace mdqn::replay {

/// Leaves 0..capacity-1 hold priorities; internal nodes hold the sum of their children. The tree is
/// padded to a power of two with zero leaves, so any capacity works. Parents are recomputed from
/// their children on every update (never incremented), so the root does not drift.
class SumTree {
 public:
  /// capacity >= 1, else std::invalid_argument.
  explicit SumTree(int64_t capacity);

  int64_t capacity() const { return capacity_; }
  /// Sets leaf i to p. p must be finite and >= 0 and i in [0, capacity), else std::invalid_argument
  /// (the tree is left unchanged).
  void set(int64_t i, double p);
  double get(int64_t i) const;
  /// Sum of all leaves (0 for an empty tree).
  double total() const { return nodes_[1]; }

  /// The leaf i whose cumulative range [prefix(i), prefix(i) + leaf_i) contains u. u is clamped to
  /// [0, total); zero leaves are never returned. Throws std::logic_error when the total is 0.
  int64_t find(double u) const;

  /// Stratified sampling: splits [0, total) into k equal segments and draws one leaf per segment,
  /// writing k indices to `out`. Throws std::logic_error when the total is 0.
  void sample_stratified(int64_t k, Rng& rng, int64_t* out) const;

  /// Bytes held by the node array.
  size_t resident_bytes() const { return nodes_.capacity() * sizeof(double); }

 private:
  int64_t capacity_;
  int64_t base_;               // first leaf position: a power of two >= capacity
  std::vector<double> nodes_;  // 1-based heap layout, size 2 * base_
};

/// Minimum over leaves, +inf for an empty one; used for the global-max IS-weight normalisation.
class MinTree {
 public:
  explicit MinTree(int64_t capacity);
  /// p may be +inf (an empty slot); NaN and negative values are rejected.
  void set(int64_t i, double p);
  double get(int64_t i) const;
  /// Smallest leaf (+inf when every leaf is empty).
  double min() const { return nodes_[1]; }
  size_t resident_bytes() const { return nodes_.capacity() * sizeof(double); }

 private:
  int64_t capacity_;
  int64_t base_;
  std::vector<double> nodes_;
};

}  // namespace mdqn::replay
