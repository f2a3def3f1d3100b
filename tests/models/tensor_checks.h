#pragma once
// Tensor comparison helpers for the models tests: |a - b| <= atol + rtol |b| elementwise, with a
// message giving the worst element when it fails.
#include <torch/torch.h>

#include <sstream>
#include <string>

namespace mdqn::testing {

/// Empty string when `actual` matches `expected` within atol + rtol*|expected|; else a description.
inline std::string mismatch(const torch::Tensor& actual, const torch::Tensor& expected, double rtol, double atol) {
  std::ostringstream o;
  if (!actual.defined() || !expected.defined()) return "undefined tensor";
  if (actual.sizes() != expected.sizes()) {
    o << "shape " << actual.sizes() << " vs " << expected.sizes();
    return o.str();
  }
  const torch::Tensor a = actual.to(torch::kFloat64), e = expected.to(torch::kFloat64);
  const torch::Tensor excess = (a - e).abs() - (atol + rtol * e.abs());
  if (excess.numel() == 0 || excess.max().item<double>() <= 0) return "";
  const int64_t i = excess.flatten().argmax().item<int64_t>();
  o << "worst element " << i << ": " << a.flatten()[i].item<double>() << " vs " << e.flatten()[i].item<double>()
    << " (rtol " << rtol << ", atol " << atol << "), max abs diff " << (a - e).abs().max().item<double>();
  return o.str();
}

}  // namespace mdqn::testing
