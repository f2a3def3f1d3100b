// numpy-compatible SeedSequence, PCG64 and Generator draws (see numpy_rng.h). Every operation is
// ordered as numpy orders it: any change to the draw order or the arithmetic breaks bit parity.
#include "envs/numpy_rng/numpy_rng.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace mdqn::envs {

namespace {
constexpr uint32_t kInitA = 0x43b0d7e5u;
constexpr uint32_t kMultA = 0x931e8875u;
constexpr uint32_t kInitB = 0x8b51f9ddu;
constexpr uint32_t kMultB = 0x58f38dedu;
constexpr uint32_t kMixMultL = 0xca01f9ddu;
constexpr uint32_t kMixMultR = 0x4973f715u;
constexpr int kXShift = 16;

uint32_t hashmix(uint32_t value, uint32_t& hash_const) {
  value ^= hash_const;
  hash_const *= kMultA;
  value *= hash_const;
  value ^= value >> kXShift;
  return value;
}

uint32_t mix(uint32_t x, uint32_t y) {
  uint32_t r = kMixMultL * x - kMixMultR * y;
  r ^= r >> kXShift;
  return r;
}

std::vector<uint32_t> seed_words(uint64_t seed) {
  // numpy coerces an int to its 32-bit words, least significant first; 0 is one word [0].
  std::vector<uint32_t> w{static_cast<uint32_t>(seed)};
  if (seed >> 32) w.push_back(static_cast<uint32_t>(seed >> 32));
  return w;
}
}  // namespace

SeedSequence::SeedSequence(const std::vector<uint32_t>& entropy) {
  uint32_t h = kInitA;
  for (size_t i = 0; i < pool_.size(); ++i) pool_[i] = hashmix(i < entropy.size() ? entropy[i] : 0u, h);
  for (size_t src = 0; src < pool_.size(); ++src)
    for (size_t dst = 0; dst < pool_.size(); ++dst)
      if (src != dst) pool_[dst] = mix(pool_[dst], hashmix(pool_[src], h));
  for (size_t src = pool_.size(); src < entropy.size(); ++src)
    for (size_t dst = 0; dst < pool_.size(); ++dst) pool_[dst] = mix(pool_[dst], hashmix(entropy[src], h));
}

SeedSequence::SeedSequence(uint64_t seed) : SeedSequence(seed_words(seed)) {}

std::vector<uint32_t> SeedSequence::generate_state32(size_t n_words) const {
  std::vector<uint32_t> out(n_words);
  uint32_t g = kInitB;
  for (size_t k = 0; k < n_words; ++k) {
    uint32_t w = pool_[k % pool_.size()];
    w ^= g;
    g *= kMultB;
    w *= g;
    w ^= w >> kXShift;
    out[k] = w;
  }
  return out;
}

std::vector<uint64_t> SeedSequence::generate_state64(size_t n_words) const {
  const std::vector<uint32_t> w = generate_state32(2 * n_words);
  std::vector<uint64_t> out(n_words);
  for (size_t k = 0; k < n_words; ++k) out[k] = static_cast<uint64_t>(w[2 * k]) | (static_cast<uint64_t>(w[2 * k + 1]) << 32);
  return out;
}

Pcg64::Pcg64(const SeedSequence& seq) { seed(seq.generate_state64(4)); }
Pcg64::Pcg64(uint64_t seed_value) : Pcg64(SeedSequence(seed_value)) {}

namespace {
__extension__ typedef unsigned __int128 U128;
constexpr U128 kMultiplier = (static_cast<U128>(2549297995355413924ULL) << 64) | 4865540595714422341ULL;
}  // namespace

void Pcg64::seed(const std::vector<uint64_t>& w) {
  const U128 initstate = (static_cast<U128>(w[0]) << 64) | w[1];
  const U128 initseq = (static_cast<U128>(w[2]) << 64) | w[3];
  inc_ = (initseq << 1) | 1u;
  state_ = 0;
  state_ = state_ * kMultiplier + inc_;
  state_ += initstate;
  state_ = state_ * kMultiplier + inc_;
  has_cached32_ = false;
  cached32_ = 0;
}

uint64_t Pcg64::next64() {
  state_ = state_ * kMultiplier + inc_;
  const uint64_t x = static_cast<uint64_t>(state_ >> 64) ^ static_cast<uint64_t>(state_);
  const unsigned rot = static_cast<unsigned>(state_ >> 122);
  return (x >> rot) | (x << ((64u - rot) & 63u));
}

uint32_t Pcg64::next32() {
  if (has_cached32_) {
    has_cached32_ = false;
    return cached32_;
  }
  const uint64_t x = next64();
  has_cached32_ = true;
  cached32_ = static_cast<uint32_t>(x >> 32);
  return static_cast<uint32_t>(x);
}

double Pcg64::next_double() { return static_cast<double>(next64() >> 11) * (1.0 / 9007199254740992.0); }

double NumpyRng::uniform(double low, double high) {
  const double range = high - low;
  return low + range * bitgen_.next_double();
}

int64_t NumpyRng::integers(int64_t low, int64_t high) {
  if (high <= low)
    throw std::invalid_argument("NumpyRng::integers: expected low < high, got low = " + std::to_string(low) +
                                ", high = " + std::to_string(high));
  // numpy draws on the inclusive span rng = high - low - 1 (random_bounded_uint64_fill).
  const uint64_t rng = static_cast<uint64_t>(high) - static_cast<uint64_t>(low) - 1u;
  if (rng == 0) return low;
  uint64_t value = 0;
  if (rng <= 0xFFFFFFFFull) {
    if (rng == 0xFFFFFFFFull) {
      value = bitgen_.next32();
    } else {
      const uint32_t excl = static_cast<uint32_t>(rng) + 1u;
      uint64_t m = static_cast<uint64_t>(bitgen_.next32()) * excl;
      uint32_t leftover = static_cast<uint32_t>(m);
      if (leftover < excl) {
        const uint32_t threshold = (0xFFFFFFFFu - static_cast<uint32_t>(rng)) % excl;
        while (leftover < threshold) {
          m = static_cast<uint64_t>(bitgen_.next32()) * excl;
          leftover = static_cast<uint32_t>(m);
        }
      }
      value = m >> 32;
    }
  } else if (rng == ~0ull) {
    value = bitgen_.next64();
  } else {
    const uint64_t excl = rng + 1u;
    U128 m = static_cast<U128>(bitgen_.next64()) * excl;
    uint64_t leftover = static_cast<uint64_t>(m);
    if (leftover < excl) {
      const uint64_t threshold = (~0ull - rng) % excl;
      while (leftover < threshold) {
        m = static_cast<U128>(bitgen_.next64()) * excl;
        leftover = static_cast<uint64_t>(m);
      }
    }
    value = static_cast<uint64_t>(m >> 64);
  }
  return static_cast<int64_t>(static_cast<uint64_t>(low) + value);
}

namespace {
// numpy's 256-box ziggurat for the standard normal (Marsaglia & Tsang 2000, 52-bit variant),
// rebuilt here from its defining constants: right edge r and box area v.
struct NormalZiggurat {
  static constexpr double kR = 3.6541528853610088;
  static constexpr double kInvR = 0.27366123732975828;
  uint64_t ki[256];
  double wi[256];
  double fi[256];
  NormalZiggurat() {
    const double m1 = 4503599627370496.0;  // 2^52
    const double vn = 4.92867323399e-3;
    double dn = kR;
    double tn = dn;
    const double q = vn / std::exp(-0.5 * dn * dn);
    ki[0] = static_cast<uint64_t>((dn / q) * m1);
    ki[1] = 0;
    wi[0] = q / m1;
    wi[255] = dn / m1;
    fi[0] = 1.0;
    fi[255] = std::exp(-0.5 * dn * dn);
    for (int i = 254; i >= 1; --i) {
      dn = std::sqrt(-2.0 * std::log(vn / dn + std::exp(-0.5 * dn * dn)));
      ki[i + 1] = static_cast<uint64_t>((dn / tn) * m1);
      tn = dn;
      fi[i] = std::exp(-0.5 * dn * dn);
      wi[i] = dn / m1;
    }
  }
};

const NormalZiggurat& normal_ziggurat() {
  static const NormalZiggurat z;
  return z;
}
}  // namespace

double NumpyRng::standard_normal() {
  const NormalZiggurat& z = normal_ziggurat();
  for (;;) {
    uint64_t r = bitgen_.next64();
    const int idx = static_cast<int>(r & 0xff);
    r >>= 8;
    const bool negative = (r & 0x1) != 0;
    const uint64_t rabs = (r >> 1) & 0x000fffffffffffffull;
    double x = static_cast<double>(rabs) * z.wi[idx];
    if (negative) x = -x;
    if (rabs < z.ki[idx]) return x;
    if (idx == 0) {
      // The tail beyond r, sampled with 1 - U so that log never sees 0 (numpy GH 13361).
      for (;;) {
        const double xx = -NormalZiggurat::kInvR * std::log1p(-bitgen_.next_double());
        const double yy = -std::log1p(-bitgen_.next_double());
        if (yy + yy > xx * xx) return ((rabs >> 8) & 0x1) ? -(NormalZiggurat::kR + xx) : NormalZiggurat::kR + xx;
      }
    }
    const double u = bitgen_.next_double();
    if ((z.fi[idx - 1] - z.fi[idx]) * u + z.fi[idx] < std::exp(-0.5 * x * x)) return x;
  }
}

}  // namespace mdqn::envs
