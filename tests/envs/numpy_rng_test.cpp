// NumpyRng against numbers printed by numpy 2.4 (`np.random.default_rng`, `SeedSequence`,
// `PCG64.random_raw`); regenerate with the one-liners quoted next to each case.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "envs/numpy_rng/numpy_rng.h"

using mdqn::envs::NumpyRng;
using mdqn::envs::Pcg64;
using mdqn::envs::SeedSequence;

TEST_CASE("SeedSequence: generate_state(4, uint64) equals numpy for small and 2-word seeds", "[envs][numpy_rng]") {
  // SeedSequence(s).generate_state(4, np.uint64)
  struct Case { uint64_t seed; std::vector<uint64_t> words; };
  const std::vector<Case> cases = {
      {0, {0xdb2cd7e7b0f478beull, 0xabf4641a2c71ba49ull, 0x20c6ed6d9d7b8d41ull, 0x2c4099de223c39d4ull}},
      {1, {0x672d8ee56d6791ffull, 0x8ae19ca14eb1072cull, 0x4915796d1322fc4aull, 0xd0cc2bdcaba049bdull}},
      {42, {0x9f1e2e6dcd540ab7ull, 0xd57873dc79fb94b6ull, 0x7d282a1b64d420b7ull, 0x336579714692d5ffull}},
      {(1ull << 40) + 7, {0x0d8672e10e3d1a15ull, 0x9aef4ada4ecfa161ull, 0x999c1c3b83dba903ull, 0x408927dc0dc8a316ull}},
  };
  for (const auto& c : cases) {
    CAPTURE(c.seed);
    CHECK(SeedSequence(c.seed).generate_state64(4) == c.words);
  }
}

TEST_CASE("Pcg64: seeded state and first raw outputs equal numpy", "[envs][numpy_rng]") {
  Pcg64 g(0);
  // PCG64(0).state: state 35399562948360463058890781895381311971, inc 87136372517582989555478159403783844777
  __extension__ const unsigned __int128 state = (static_cast<unsigned __int128>(g.state_hi()) << 64) | g.state_lo();
  __extension__ const unsigned __int128 inc = (static_cast<unsigned __int128>(g.inc_hi()) << 64) | g.inc_lo();
  __extension__ const unsigned __int128 ten19 = 10000000000000000000ull;
  // Compared in base-10^19 chunks of those decimal numbers.
  CHECK(static_cast<uint64_t>(state / ten19 / ten19) == 0ull);
  CHECK(static_cast<uint64_t>(state / ten19) == 3539956294836046305ull);
  CHECK(static_cast<uint64_t>(state % ten19) == 8890781895381311971ull);
  CHECK(static_cast<uint64_t>(inc / ten19) == 8713637251758298955ull);
  CHECK(static_cast<uint64_t>(inc % ten19) == 5478159403783844777ull);
  // PCG64(s).random_raw(3)
  CHECK(g.next64() == 0xa30febcfd9c2825full);
  CHECK(g.next64() == 0x4510bdf882d9d721ull);
  CHECK(g.next64() == 0x0a7d3da94ecde8b8ull);
  Pcg64 h((1ull << 40) + 7);
  CHECK(h.next64() == 0xd46e9e2034de21aaull);
  CHECK(h.next64() == 0x415badc99c087675ull);
  CHECK(h.next64() == 0x275ed40f045acb84ull);
}

TEST_CASE("NumpyRng: interleaved integers, uniform and random draws equal default_rng(42)", "[envs][numpy_rng]") {
  // g = default_rng(42); repeat 4x: integers(0,3), uniform(0.9,1.1), integers(-9999,9999), random(),
  // integers(0,10**12), integers(5,6). The 32-bit cache makes the order of mixed draws matter.
  NumpyRng g(42);
  const std::vector<int64_t> i3 = {0, 0, 1, 2};
  const std::vector<double> u = {0x1.f9bdbc270fd40p-1, 0x1.185a13c91af4bp+0, 0x1.faeb65aa55fd8p-1, 0x1.10868042ae342p+0};
  const std::vector<int64_t> i9999 = {5478, -8116, -7437, 2877};
  const std::vector<double> r = {0x1.b79a2584ddb42p-1, 0x1.85b41a5f78b48p-1, 0x1.7bb27a2e005c4p-2, 0x1.c60e5f2a2e84ep-2};
  const std::vector<int64_t> big = {697368029059, 786064305276, 926764988848, 227238721784};
  for (size_t k = 0; k < 4; ++k) {
    CAPTURE(k);
    CHECK(g.integers(0, 3) == i3[k]);
    CHECK(g.uniform(0.9, 1.1) == u[k]);
    CHECK(g.integers(-9999, 9999) == i9999[k]);
    CHECK(g.random() == r[k]);
    CHECK(g.integers(0, 1000000000000) == big[k]);
    CHECK(g.integers(5, 6) == 5);
  }
}

TEST_CASE("NumpyRng: the highway-fast-v0 seed-0 draws of the spec (G1)", "[envs][numpy_rng]") {
  NumpyRng g(0);
  CHECK(g.integers(3) == 2);
  CHECK(g.uniform(0.9, 1.1) == 0.9539573427527741);
  g.integers(3);
  CHECK(g.uniform(21.0, 24.0) == 21.122920571808585);
}

TEST_CASE("NumpyRng: standard_normal tracks numpy to 1e-10 relative", "[envs][numpy_rng]") {
  // default_rng(7).standard_normal(4), then normal(2.0, 3.0)
  NumpyRng g(7);
  const std::vector<double> want = {0x1.427a31c1ffc58p-10, 0x1.31ea59a5b303ep-2, -0x1.18b7980d81558p-2,
                                    -0x1.c7fba74b18102p-1};
  for (double w : want) CHECK(g.standard_normal() == Approx(w).epsilon(1e-10));
  CHECK(g.normal(2.0, 3.0) == Approx(0x1.45a02c2b71e24p-1).epsilon(1e-10));
}

TEST_CASE("NumpyRng: standard_normal has mean 0 and variance 1", "[envs][numpy_rng]") {
  NumpyRng g(123);
  const int n = 200000;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = g.standard_normal();
    sum += x;
    sum2 += x * x;
  }
  CHECK(std::abs(sum / n) < 0.01);
  CHECK(std::abs(sum2 / n - 1.0) < 0.02);
}

TEST_CASE("NumpyRng: integers with an empty range throws naming both bounds", "[envs][numpy_rng]") {
  NumpyRng g(0);
  CHECK_THROWS_WITH(g.integers(3, 3), Catch::Contains("low = 3") && Catch::Contains("high = 3"));
}
