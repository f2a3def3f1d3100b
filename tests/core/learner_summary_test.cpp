// core::summarize_update: the CPU reads a step's numbers in place, CUDA gathers them into one copy;
// both must give the same bits and name the same first non-finite quantity.
#include "tests/support/catch_torch.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "core/learner.h"

namespace {

using mdqn::core::summarize_update;
using mdqn::core::UpdateStats;
using mdqn::core::UpdateTensors;

// A step's tensors as the learner makes them for `members` members (q requires grad, like the
// online network's output).
UpdateTensors random_step(int64_t batch, int64_t members = 1) {
  UpdateTensors t;
  t.q = torch::randn({members, batch}).requires_grad_(true);
  t.target = torch::randn({members, batch});
  t.td = t.q - t.target;
  t.loss = (t.td * t.td).mean(1);
  t.grad_norm = torch::rand({members}).mul_(3);
  return t;
}

void check_same(const UpdateStats& a, const UpdateStats& b) {
  CHECK(a.non_finite == b.non_finite);
  // Bitwise, NaN included: compare the representations.
  auto same = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
  CHECK(same(a.loss, b.loss));
  CHECK(same(a.grad_norm, b.grad_norm));
  CHECK(same(a.mean_q, b.mean_q));
  REQUIRE(a.abs_td.size() == b.abs_td.size());
  for (size_t i = 0; i < a.abs_td.size(); ++i) CHECK(same(a.abs_td[i], b.abs_td[i]));
}

}  // namespace

TEST_CASE("summarize_update: in place and one copy give the same bits", "[core][learner]") {
  torch::manual_seed(3);
  for (int64_t members : {1, 3})
    for (int64_t batch : {1, 7, 64}) {
      const UpdateTensors t = random_step(batch, members);
      const auto va = summarize_update(t, /*one_device_copy=*/false);
      const auto vb = summarize_update(t, /*one_device_copy=*/true);
      REQUIRE(va.size() == static_cast<size_t>(members));
      REQUIRE(vb.size() == va.size());
      for (int64_t m = 0; m < members; ++m) {
        const UpdateStats& a = va[m];
        check_same(a, vb[m]);
        CHECK(a.non_finite.empty());
        CHECK(a.loss == Approx(t.loss[m].item<double>()));
        CHECK(a.grad_norm == Approx(t.grad_norm[m].item<double>()));
        CHECK(a.abs_td.size() == static_cast<size_t>(batch));
        CHECK(a.abs_td[0] == Approx(std::abs(t.td[m][0].item<double>())));
      }
    }
}

TEST_CASE("summarize_update: both name the first non-finite quantity of the member it is in", "[core][learner]") {
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  struct Case {
    std::string expected;
    void (*spoil)(UpdateTensors&, float, float);  // spoils member 1 of 3
  };
  const Case cases[] = {
      {"Q-values", [](UpdateTensors& t, float n, float) { t.q = t.q.detach().clone(); t.q[1][2] = n; }},
      {"TD targets", [](UpdateTensors& t, float, float i) { t.target[1][5] = -i; }},
      {"TD loss", [](UpdateTensors& t, float n, float) { t.loss = t.loss.detach().clone(); t.loss[1] = n; }},
      {"gradient norm", [](UpdateTensors& t, float, float i) { t.grad_norm[1] = i; }},
      {"priorities", [](UpdateTensors& t, float n, float) { t.td = t.td.detach().clone(); t.td[1][0] = n; }},
      // Two at once: the earlier in the list is named.
      {"Q-values", [](UpdateTensors& t, float n, float i) {
         t.q = t.q.detach().clone(), t.q[1][0] = i, t.grad_norm[1] = n;
       }},
  };
  torch::manual_seed(4);
  for (const Case& c : cases) {
    UpdateTensors t = random_step(8, 3);
    c.spoil(t, nan, inf);
    const auto a = summarize_update(t, false), b = summarize_update(t, true);
    INFO(c.expected);
    CHECK(a[1].non_finite == c.expected);
    CHECK(a[0].non_finite.empty());
    CHECK(a[2].non_finite.empty());
    for (size_t m = 0; m < 3; ++m) check_same(a[m], b[m]);
  }
}
