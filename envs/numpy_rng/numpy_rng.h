#pragma once
// A bit-exact re-implementation of numpy's `np.random.default_rng(seed)`: SeedSequence -> PCG64
// (XSL-RR 128/64) -> Generator draws, for the draws our upstream envs use (numpy 1.17 .. 2.x).
// Follows numpy/random/src/{pcg64,distributions}.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mdqn::envs {

/// numpy.random.SeedSequence with pool size 4 (no spawn key).
class SeedSequence {
 public:
  /// Entropy as 32-bit words, least significant first (numpy's int -> uint32 array coercion).
  explicit SeedSequence(const std::vector<uint32_t>& entropy);
  /// A non-negative integer seed, as `SeedSequence(seed)` in Python.
  explicit SeedSequence(uint64_t seed);

  /// `generate_state(n, np.uint32)`.
  std::vector<uint32_t> generate_state32(std::size_t n_words) const;
  /// `generate_state(n, np.uint64)`: pairs of 32-bit words, the first of each pair the low half.
  std::vector<uint64_t> generate_state64(std::size_t n_words) const;

  const std::array<uint32_t, 4>& pool() const { return pool_; }

 private:
  std::array<uint32_t, 4> pool_{};
};

/// numpy.random.PCG64 bit generator, including its one-word cache for 32-bit draws.
class Pcg64 {
 public:
  /// Seeded as numpy does: 4 words from the SeedSequence, state = w0:w1, increment seed = w2:w3.
  explicit Pcg64(const SeedSequence& seq);
  /// Same as Pcg64(SeedSequence(seed)).
  explicit Pcg64(uint64_t seed);

  uint64_t next64();
  /// The low half of a fresh 64-bit output, then its high half on the next call (numpy's cache).
  uint32_t next32();
  /// Uniform double in [0, 1): (next64 >> 11) * 2^-53.
  double next_double();

  /// The 128-bit state and increment as (high, low) halves, for tests against numpy's state dict.
  uint64_t state_hi() const { return static_cast<uint64_t>(state_ >> 64); }
  uint64_t state_lo() const { return static_cast<uint64_t>(state_); }
  uint64_t inc_hi() const { return static_cast<uint64_t>(inc_ >> 64); }
  uint64_t inc_lo() const { return static_cast<uint64_t>(inc_); }

 private:
  __extension__ typedef unsigned __int128 U128;
  void seed(const std::vector<uint64_t>& words);
  U128 state_ = 0;
  U128 inc_ = 0;
  bool has_cached32_ = false;
  uint32_t cached32_ = 0;
};

/// numpy.random.Generator over PCG64: `NumpyRng(seed)` draws exactly what `default_rng(seed)` draws.
/// Array draws (`size=n`) in numpy equal n scalar draws in a row, so only scalar draws are offered.
class NumpyRng {
 public:
  explicit NumpyRng(uint64_t seed) : bitgen_(seed) {}
  explicit NumpyRng(const SeedSequence& seq) : bitgen_(seq) {}

  /// `random()`: uniform in [0, 1).
  double random() { return bitgen_.next_double(); }
  /// `uniform(low, high)` = low + (high - low) * random(); (high - low) is rounded first, as numpy.
  double uniform(double low, double high);
  /// `integers(low, high)` (int64 dtype, high exclusive): Lemire's method on 32-bit draws when the
  /// range fits in 32 bits, else on 64-bit draws. A one-value range returns low without drawing.
  /// Throws std::invalid_argument if high <= low.
  int64_t integers(int64_t low, int64_t high);
  /// `integers(0, n)`; this is also `choice(n)` for an integer n.
  int64_t integers(int64_t high) { return integers(0, high); }
  /// `standard_normal()`: numpy's 256-box ziggurat with the same bit slicing and draw order. The
  /// box tables are rebuilt at start-up in double precision, while numpy ships tables computed at
  /// higher precision: values agree to ~1e-11 relative and the stream stays aligned except when a
  /// draw lands within that distance of a box edge (rare). Not bit-exact; no env we port needs it.
  double standard_normal();
  /// `normal(loc, scale)` = loc + scale * standard_normal().
  double normal(double loc, double scale) { return loc + scale * standard_normal(); }

  Pcg64& bit_generator() { return bitgen_; }

 private:
  Pcg64 bitgen_;
};

}  // namespace mdqn::envs
