#pragma once
// The replay buffer's random source: a seeded mt19937_64 whose full state can be saved and restored,
// with draws computed by hand so that sequences do not depend on the standard library's distributions.
#include <cstdint>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>

namespace mdqn::replay {

class Rng {
 public:
  explicit Rng(uint64_t seed = 0) : engine_(seed) {}

  /// Uniform double in [0, 1) with 53 random bits.
  double uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  /// Uniform integer in [0, n), n >= 1. Plain modulo: the bias is below n / 2^64, negligible for
  /// any buffer that fits in memory.
  uint64_t below(uint64_t n) { return engine_() % n; }

  /// Text form of the engine state (the standard's operator<<), for checkpoints.
  std::string state() const {
    std::ostringstream out;
    out << engine_;
    return out.str();
  }
  void set_state(const std::string& s) {
    std::istringstream in(s);
    in >> engine_;
    if (in.fail()) throw std::runtime_error("Rng::set_state: malformed mt19937_64 state");
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace mdqn::replay
