// Tests of ops::selective_scan's autograd node (SelectiveScanBackward): what autograd users rely on
// beyond the gradients' values, which selective_scan_test.cpp checks against the reference.
#include "tests/support/catch_torch.h"

#include <string>
#include <vector>

#include "models/ops/selective_scan.h"
#include "tests/models/scan_test_inputs.h"
#include "tests/models/tensor_checks.h"

namespace {

using namespace mdqn::testing::scan;

// The message of the c10::Error fn throws, or "" if it throws none.
template <class F>
std::string error_of(F&& fn) {
  try {
    fn();
  } catch (const c10::Error& e) {
    return e.what_without_backtrace();
  }
  return "";
}

// The CPU, and the GPU when there is one (then the node's backward runs on the engine's device
// thread, and its errors cross back to the caller).
std::vector<torch::Device> devices() {
  std::vector<torch::Device> d{torch::kCPU};
  if (torch::cuda::is_available()) d.emplace_back(torch::kCUDA);
  return d;
}

// The default case's inputs on `dev`, as plain tensors (no grad).
Inputs inputs_on(torch::Device dev) {
  const Inputs c = make_inputs(Case{}, torch::kFloat32);
  Inputs in;
  const auto to = [&](const torch::Tensor& t) { return t.defined() ? t.to(dev) : t; };
  in.u = to(c.u), in.delta = to(c.delta), in.A = to(c.A), in.B = to(c.B), in.C = to(c.C);
  in.D = to(c.D), in.z = to(c.z), in.bias = to(c.bias);
  return in;
}

}  // namespace

TEST_CASE("selective_scan autograd: the node is named and gradients reach only inputs that require them",
          "[models][selective_scan][cuda]") {
  for (const torch::Device dev : devices()) {
    INFO("device " << dev);
    const Inputs base = inputs_on(dev);
    Inputs all = with_grad(base, torch::kFloat32);
    const torch::Tensor out_all = run_fused(all, true);
    REQUIRE(out_all.grad_fn());
    CHECK(out_all.grad_fn()->name() == "mdqn::ops::SelectiveScanBackward");
    const torch::Tensor g = torch::randn_like(out_all);
    out_all.backward(g);

    // Only delta and C require grad; u arrives through an op of its own (a non-leaf input).
    Inputs some = base;
    some.delta = base.delta.clone().set_requires_grad(true);
    some.C = base.C.clone().set_requires_grad(true);
    torch::Tensor u_leaf = base.u.clone().set_requires_grad(true);
    some.u = u_leaf * 1.0;
    run_fused(some, true).backward(g);
    CHECK(torch::equal(some.delta.grad(), all.delta.grad()));
    CHECK(torch::equal(some.C.grad(), all.C.grad()));
    CHECK(torch::equal(u_leaf.grad(), all.u.grad()));
    for (const torch::Tensor* t : {&some.A, &some.B, &some.D, &some.z, &some.bias}) CHECK_FALSE(t->grad().defined());
  }
}

TEST_CASE("selective_scan autograd: a second backward needs retain_graph, and with it gradients accumulate",
          "[models][selective_scan][cuda]") {
  for (const torch::Device dev : devices()) {
    INFO("device " << dev);
    Inputs in = with_grad(inputs_on(dev), torch::kFloat32);
    const torch::Tensor out = run_fused(in, true);
    const torch::Tensor g = torch::randn_like(out);
    out.backward(g, /*retain_graph=*/true);
    const torch::Tensor once = in.u.grad().clone();
    out.backward(g);
    CHECK(torch::allclose(in.u.grad(), 2 * once));
    const std::string e = error_of([&] { out.backward(g); });
    INFO(e);
    CHECK(e.find("second time") != std::string::npos);
  }
}

TEST_CASE("selective_scan autograd: an input changed in place after the forward is reported, not used",
          "[models][selective_scan][cuda]") {
  for (const torch::Device dev : devices()) {
    INFO("device " << dev);
    Inputs in = with_grad(inputs_on(dev), torch::kFloat32);
    torch::Tensor delta = in.delta * 1.0;  // a non-leaf, so it may be changed in place
    Inputs used = in;
    used.delta = delta;
    const torch::Tensor out = run_fused(used, true);
    {
      torch::NoGradGuard no_grad;
      delta.add_(1.0);
    }
    const std::string e = error_of([&] { out.backward(torch::ones_like(out)); });
    INFO(e);
    CHECK(e.find("modified by an inplace operation") != std::string::npos);
  }
}

TEST_CASE("selective_scan autograd: a double backward (create_graph) is refused with a clear error",
          "[models][selective_scan][cuda]") {
  for (const torch::Device dev : devices()) {
    INFO("device " << dev);
    Inputs in = with_grad(inputs_on(dev), torch::kFloat32);
    const torch::Tensor out = run_fused(in, true);
    const std::string e =
        error_of([&] { torch::autograd::grad({out.sum()}, {in.u}, {}, /*retain_graph=*/true, /*create_graph=*/true); });
    INFO(e);
    CHECK(e.find("selective_scan: double backward (create_graph=true) is not supported") != std::string::npos);
    // Without create_graph the same graph still differentiates.
    const auto gu = torch::autograd::grad({out.sum()}, {in.u});
    CHECK(gu[0].defined());
  }
}

TEST_CASE("selective_scan autograd: the backward's gradients become the leaves' .grad without a copy",
          "[models][selective_scan][cuda]") {
  // AccumulateGrad takes a gradient as the leaf's .grad only when nothing else holds it and its
  // strides match the leaf's; otherwise it clones it (a kernel and an allocation per input, host time
  // that would dominate at RL sizes). With contiguous inputs every gradient comes from the backward's
  // one GradPool allocation, so stolen gradients all share that storage; cloned ones would not.
  for (const torch::Device dev : devices()) {
    INFO("device " << dev);
    Inputs in = with_grad(inputs_on(dev), torch::kFloat32);
    for (const torch::Tensor* t : {&in.u, &in.delta, &in.z}) REQUIRE(t->is_contiguous());
    run_fused(in, true).backward(torch::ones({in.u.sizes()}, in.u.options()));
    REQUIRE(in.u.grad().defined());
    CHECK(in.u.grad().strides() == in.u.strides());
    for (const torch::Tensor* t : {&in.delta, &in.A, &in.B, &in.C, &in.D, &in.z, &in.bias}) {
      REQUIRE(t->grad().defined());
      CHECK(t->grad().sizes() == t->sizes());
      CHECK(t->grad().strides() == t->strides());
      CHECK(t->grad().is_alias_of(in.u.grad()));
    }
  }
}
