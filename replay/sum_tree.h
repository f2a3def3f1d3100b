#pragma once
// Blocked sum tree over a fixed number of non-negative float32 leaves with double-precision sums:
// O(log N + B) updates, prefix-sum search and stratified sampling for proportional PER (Schaul et al.
// 2016), optionally with the smallest positive leaf for global-max IS normalisation.
#include <cstdint>
#include <vector>

#include "replay/rng.h"

namespace mdqn::replay {

/// Leaves 0..capacity-1 hold priorities as float32 (4 bytes each: a double leaf plus a full binary
/// tree cost 16-21 bytes per transition, more than the metadata of a 25-dim transition). Leaves are
/// grouped in blocks of kBlock; each block's sum is recomputed in double from its leaves (4 lanes)
/// on every update, and a binary tree of doubles over the blocks holds the partial sums. So
/// sums are doubles that never drift (no incremental updates) and the tree costs about
/// 4 + 16 / kBlock bytes per leaf. With track_min, a float tree of per-block minima of the positive
/// leaves is kept as well (about 8 / kBlock bytes per leaf), and nothing otherwise.
class SumTree {
 public:
  static constexpr int64_t kBlock = 64;

  /// capacity >= 1, else std::invalid_argument.
  explicit SumTree(int64_t capacity, bool track_min = false);

  int64_t capacity() const { return capacity_; }
  /// The leaf value p becomes: p rounded to the nearest float32. Every caller that needs the stored
  /// value (tests, IS weights) goes through this or get(), so rounding is the same everywhere.
  static double rounded(double p) { return static_cast<double>(static_cast<float>(p)); }
  /// Sets leaf i to rounded(p). p must be finite, >= 0 and <= FLT_MAX and i in [0, capacity), else
  /// std::invalid_argument (the tree is left unchanged).
  void set(int64_t i, double p);
  double get(int64_t i) const;
  /// Replaces every leaf (values validated as in set()), rebuilding the sums in O(N).
  void assign(const std::vector<float>& leaves);
  /// The leaves as stored (for checkpoints).
  const std::vector<float>& leaves() const { return leaves_; }
  /// Sum of all leaves (0 for an empty tree).
  double total() const { return nodes_[1]; }
  /// Smallest positive leaf, +inf when none; std::logic_error unless constructed with track_min.
  double min_positive() const;

  /// The leaf i whose cumulative range [prefix(i), prefix(i) + leaf_i) contains u. u is clamped to
  /// [0, total); zero leaves are never returned. Throws std::logic_error when the total is 0.
  int64_t find(double u) const;

  /// Stratified sampling: splits [0, total) into k equal segments and draws one leaf per segment,
  /// writing k indices to `out`. Throws std::logic_error when the total is 0.
  void sample_stratified(int64_t k, Rng& rng, int64_t* out) const;

  /// Bytes held by the leaves, block sums and (when tracked) block minima.
  size_t resident_bytes() const {
    return leaves_.capacity() * sizeof(float) + nodes_.capacity() * sizeof(double) +
           min_nodes_.capacity() * sizeof(float);
  }

 private:
  void refresh_block(int64_t block);

  int64_t capacity_;
  int64_t base_;                 // first block node: a power of two >= number of blocks
  std::vector<float> leaves_;    // capacity_ priorities
  std::vector<double> nodes_;    // 1-based heap over blocks, size 2 * base_; nodes_[base_ + b] = block sum
  std::vector<float> min_nodes_; // same layout, minimum positive leaf (+inf if none); empty unless tracked
};

}  // namespace mdqn::replay
