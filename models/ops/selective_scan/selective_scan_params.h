#pragma once
// POD description of one selective-scan call: sizes, element strides, raw pointers and flags.
// It includes no ATen or CUDA header, so the CPU and the CUDA kernels share it.
#include <cstdint>

namespace mdqn::ops {

/// Forward inputs and output. Strides are in elements and 64-bit (mamba-ssm#880 overflowed 32-bit ones).
/// Shape legend: u, delta, z, out (batch, dim, seqlen); A (dim, dstate); B, C (batch, ngroups, dstate,
/// seqlen); D, delta_bias (dim). Absent optional inputs have a null pointer.
/// Channels of u, delta, z, out (and of the backward's dout, du, ddelta, dz) are addressed per B/C
/// group: channel d is at (d / dim_per_group) * X_group_stride + (d % dim_per_group) * X_d_stride.
/// One (batch, dim, seqlen) tensor has X_group_stride = dim_per_group * X_d_stride, the only layout
/// the CUDA kernels take; a population of P runs, one group per member, puts its member stride there.
struct SelectiveScanParams {
  int64_t batch = 0, dim = 0, seqlen = 0, dstate = 0, ngroups = 1;
  int64_t dim_per_group = 0;  ///< dim / ngroups; channel d reads B/C group d / dim_per_group

  int64_t u_batch_stride = 0, u_group_stride = 0, u_d_stride = 0, u_l_stride = 0;
  int64_t delta_batch_stride = 0, delta_group_stride = 0, delta_d_stride = 0, delta_l_stride = 0;
  int64_t z_batch_stride = 0, z_group_stride = 0, z_d_stride = 0, z_l_stride = 0;
  int64_t out_batch_stride = 0, out_group_stride = 0, out_d_stride = 0, out_l_stride = 0;
  int64_t A_d_stride = 0, A_n_stride = 0;
  int64_t B_batch_stride = 0, B_group_stride = 0, B_n_stride = 0, B_l_stride = 0;
  int64_t C_batch_stride = 0, C_group_stride = 0, C_n_stride = 0, C_l_stride = 0;
  int64_t D_stride = 0, delta_bias_stride = 0;

  bool delta_softplus = false;
  /// Only the last time step's output: out (and in the backward dout) is (batch, dim), its l stride
  /// unused. The state still runs over every step; the CPU kernels skip the other steps' output
  /// reductions and, in the backward, their dy terms (which are zero).
  bool last_only = false;

  const void* u_ptr = nullptr;
  const void* delta_ptr = nullptr;
  const void* A_ptr = nullptr;
  const void* B_ptr = nullptr;
  const void* C_ptr = nullptr;
  const void* D_ptr = nullptr;           ///< optional
  const void* z_ptr = nullptr;           ///< optional
  const void* delta_bias_ptr = nullptr;  ///< optional
  void* out_ptr = nullptr;
  /// CPU kernels only (null for CUDA): y before the gate, (batch, dim, seqlen) contiguous. A forward
  /// that will be differentiated writes it when given; the CPU backward of a gated (z), full
  /// (not last_only) scan requires it and reads it for dz instead of recomputing every step's <C, h>.
  void* ypre_ptr = nullptr;
};

/// Backward: the forward params plus the upstream gradient and the gradient outputs. Gradient
/// outputs are tensors shaped like their inputs, contiguous except du / ddelta / dz (strides below;
/// B/C grads as (batch, ngroups, dstate, seqlen)); dD / ddelta_bias / dz are null when the matching
/// input is absent.
struct SelectiveScanBwdParams : SelectiveScanParams {
  int64_t dout_batch_stride = 0, dout_group_stride = 0, dout_d_stride = 0, dout_l_stride = 0;
  /// Element strides of du, ddelta, dz (batch, dim, seqlen). The CPU kernels honour any strides (the
  /// op gives these gradients their inputs' memory layout there); the CUDA kernels require the
  /// contiguous (batch, dim, seqlen) layout, which the op allocates for CUDA inputs.
  int64_t du_batch_stride = 0, du_group_stride = 0, du_d_stride = 0, du_l_stride = 0;
  int64_t ddelta_batch_stride = 0, ddelta_group_stride = 0, ddelta_d_stride = 0, ddelta_l_stride = 0;
  int64_t dz_batch_stride = 0, dz_group_stride = 0, dz_d_stride = 0, dz_l_stride = 0;
  const void* dout_ptr = nullptr;
  void* du_ptr = nullptr;
  void* ddelta_ptr = nullptr;
  void* dA_ptr = nullptr;
  void* dB_ptr = nullptr;
  void* dC_ptr = nullptr;
  void* dD_ptr = nullptr;
  void* dz_ptr = nullptr;
  void* ddelta_bias_ptr = nullptr;
};

}  // namespace mdqn::ops
