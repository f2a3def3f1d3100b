#include "replay/sum_tree.h"

#include <cfloat>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <catch2/catch.hpp>

using mdqn::replay::Rng;
using mdqn::replay::SumTree;

TEST_CASE("SumTree: an empty tree has total 0 and refuses to sample", "[replay][sum_tree]") {
  SumTree t(5);
  CHECK(t.total() == 0.0);
  CHECK_THROWS_AS(t.find(0.0), std::logic_error);
  Rng rng(1);
  int64_t out[4];
  CHECK_THROWS_AS(t.sample_stratified(4, rng, out), std::logic_error);
  CHECK_THROWS_AS(SumTree(0), std::invalid_argument);
}

TEST_CASE("SumTree: a single leaf is found for every query", "[replay][sum_tree]") {
  SumTree t(1);
  t.set(0, 2.5);
  CHECK(t.total() == 2.5);
  for (double u : {-1.0, 0.0, 1.0, 2.4999, 2.5, 10.0}) CHECK(t.find(u) == 0);
}

TEST_CASE("SumTree: capacity that is not a power of two maps prefix sums to leaves", "[replay][sum_tree]") {
  SumTree t(7);
  const std::vector<double> p = {1, 0, 2, 3, 0, 0.5, 4};
  for (int i = 0; i < 7; ++i) t.set(i, p[i]);
  CHECK(t.total() == Approx(10.5));
  // Cumulative: [0,1) -> 0, [1,3) -> 2, [3,6) -> 3, [6,6.5) -> 5, [6.5,10.5) -> 6.
  CHECK(t.find(0.0) == 0);
  CHECK(t.find(0.999) == 0);
  CHECK(t.find(1.0) == 2);
  CHECK(t.find(2.999) == 2);
  CHECK(t.find(3.0) == 3);
  CHECK(t.find(6.2) == 5);
  CHECK(t.find(6.5) == 6);
  CHECK(t.find(10.5) == 6);  // clamped below the total
  CHECK(t.find(1e9) == 6);
  // Zero leaves are never returned, even for queries exactly on their boundaries.
  for (double u = 0; u < 10.5; u += 0.01) {
    const int64_t i = t.find(u);
    REQUIRE(i >= 0);
    REQUIRE(i < 7);
    REQUIRE(p[i] > 0);
  }
  CHECK_THROWS_AS(t.set(7, 1.0), std::invalid_argument);
  CHECK_THROWS_AS(t.get(-1), std::invalid_argument);
}

TEST_CASE("SumTree: the total after many updates matches a direct sum to 1e-9", "[replay][sum_tree]") {
  const int64_t n = 1000;
  SumTree t(n);
  std::vector<double> direct(n, 0.0);
  Rng rng(42);
  for (int step = 0; step < 200000; ++step) {
    const auto i = static_cast<int64_t>(rng.below(n));
    // Mix magnitudes so naive incremental updates would drift.
    const double v = rng.uniform01() < 0.1 ? rng.uniform01() * 1e6 : rng.uniform01() * 1e-3;
    t.set(i, v);
    direct[i] = SumTree::rounded(v);  // leaves are float32; the sums must not drift from them
  }
  double sum = 0;
  for (double v : direct) sum += v;
  CHECK(std::abs(t.total() - sum) <= 1e-9 * sum);
  for (int64_t i = 0; i < n; ++i) REQUIRE(t.get(i) == direct[i]);
}

TEST_CASE("SumTree: leaves are float32, sums double, across block boundaries", "[replay][sum_tree]") {
  const int64_t n = 3 * SumTree::kBlock + 5;  // several blocks, the last one partial
  SumTree t(n);
  double sum = 0;
  for (int64_t i = 0; i < n; ++i) {
    const double v = 0.1 * double(i % 13) + 1e-3;
    t.set(i, v);
    CHECK(t.get(i) == double(float(v)));
    sum += double(float(v));
  }
  CHECK(std::abs(t.total() - sum) <= 1e-12 * sum);
  // Every prefix boundary maps to the leaf it starts.
  double prefix = 0;
  for (int64_t i = 0; i < n; ++i) {
    REQUIRE(t.find(prefix) == i);
    prefix += t.get(i);
  }
  // Values a float32 leaf cannot hold are refused, not silently saturated.
  CHECK_THROWS_AS(t.set(0, 1e39), std::invalid_argument);
  t.set(0, FLT_MAX);
  CHECK(t.get(0) == double(FLT_MAX));
  SumTree r(n);
  r.assign(std::vector<float>(t.leaves()));
  CHECK(r.total() == t.total());
  CHECK_THROWS_AS(r.assign(std::vector<float>(3, 1.f)), std::invalid_argument);
}

TEST_CASE("SumTree: NaN, inf and negative priorities are rejected and leave the tree intact", "[replay][sum_tree]") {
  SumTree t(4);
  t.set(1, 3.0);
  for (double bad : {std::nan(""), std::numeric_limits<double>::infinity(), -1.0}) {
    CHECK_THROWS_AS(t.set(1, bad), std::invalid_argument);
    CHECK(t.get(1) == 3.0);
    CHECK(t.total() == 3.0);
  }
  CHECK_THROWS_WITH(t.set(2, -0.5), Catch::Contains("finite and >= 0") && Catch::Contains("index 2"));
}

TEST_CASE("SumTree: stratified sampling draws one leaf per segment", "[replay][sum_tree]") {
  SumTree t(4);
  for (int i = 0; i < 4; ++i) t.set(i, 1.0);
  Rng rng(3);
  int64_t out[4];
  t.sample_stratified(4, rng, out);
  // Equal leaves and 4 segments: segment j can only land on leaf j.
  for (int j = 0; j < 4; ++j) CHECK(out[j] == j);
}

TEST_CASE("SumTree: track_min gives the smallest positive leaf, +inf when none", "[replay][sum_tree]") {
  SumTree m(3 * SumTree::kBlock, true);
  CHECK(std::isinf(m.min_positive()));
  m.set(3, 2.0);
  m.set(2 * SumTree::kBlock + 1, 0.5);
  CHECK(m.min_positive() == 0.5);
  m.set(2 * SumTree::kBlock + 1, 0.0);  // a cleared slot does not count as the minimum
  CHECK(m.min_positive() == 2.0);
  m.set(3, 0.0);
  CHECK(std::isinf(m.min_positive()));
  CHECK_THROWS_AS(SumTree(4).min_positive(), std::logic_error);
}
