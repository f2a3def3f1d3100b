#pragma once
// Inputs of the selective-scan tests: a case description, inputs drawn as in mamba-ssm's
// test_selective_scan, leaf copies that require grad, and their gradients after backward.
#include <torch/torch.h>

#include <string>
#include <vector>

#include "models/ops/selective_scan.h"

namespace mdqn::testing::scan {

struct Case {
  int64_t L = 10, N = 8, G = 1;
  bool has_D = true, has_z = true, has_bias = true, softplus = true;
  int64_t Bsz = 2, Dm = 4;
};

inline std::string describe(const Case& c) {
  return "L=" + std::to_string(c.L) + " N=" + std::to_string(c.N) + " G=" + std::to_string(c.G) +
         " D=" + std::to_string(c.has_D) + " z=" + std::to_string(c.has_z) + " bias=" + std::to_string(c.has_bias) +
         " softplus=" + std::to_string(c.softplus);
}

// Inputs as in mamba-ssm's test_selective_scan (seed 0, A = -0.5 U, delta = 0.5 U, the rest N(0, 1)).
struct Inputs {
  torch::Tensor u, delta, A, B, C, D, z, bias;
  std::vector<torch::Tensor> all() const { return {u, delta, A, B, C, D, z, bias}; }
};

inline Inputs make_inputs(const Case& c, torch::Dtype dtype) {
  torch::manual_seed(0);
  const auto o = torch::TensorOptions().dtype(dtype);
  Inputs in;
  in.u = torch::randn({c.Bsz, c.Dm, c.L}, o);
  in.delta = 0.5 * torch::rand({c.Bsz, c.Dm, c.L}, o);
  in.A = -0.5 * torch::rand({c.Dm, c.N}, o);
  std::vector<int64_t> bc = c.G == 1 ? std::vector<int64_t>{c.Bsz, c.N, c.L} : std::vector<int64_t>{c.Bsz, c.G, c.N, c.L};
  in.B = torch::randn(bc, o);
  in.C = torch::randn(bc, o);
  if (c.has_D) in.D = torch::randn({c.Dm}, o);
  if (c.has_z) in.z = torch::randn({c.Bsz, c.Dm, c.L}, o);
  if (c.has_bias) in.bias = 0.5 * torch::rand({c.Dm}, o);
  return in;
}

inline c10::optional<torch::Tensor> opt(const torch::Tensor& t) {
  return t.defined() ? c10::optional<torch::Tensor>(t) : c10::nullopt;
}

inline torch::Tensor run_fused(const Inputs& in, bool softplus) {
  return mdqn::ops::selective_scan(in.u, in.delta, in.A, in.B, in.C, opt(in.D), opt(in.z), opt(in.bias), softplus);
}

inline Inputs with_grad(const Inputs& src, torch::Dtype dtype) {
  Inputs in;
  auto leaf = [&](const torch::Tensor& t) {
    return t.defined() ? t.detach().to(dtype).clone().set_requires_grad(true) : torch::Tensor();
  };
  in.u = leaf(src.u), in.delta = leaf(src.delta), in.A = leaf(src.A), in.B = leaf(src.B), in.C = leaf(src.C);
  in.D = leaf(src.D), in.z = leaf(src.z), in.bias = leaf(src.bias);
  return in;
}

inline std::vector<torch::Tensor> grads(const Inputs& in) {
  std::vector<torch::Tensor> g;
  for (const auto& t : in.all()) g.push_back(t.defined() ? t.grad() : torch::Tensor());
  return g;
}

}  // namespace mdqn::testing::scan
