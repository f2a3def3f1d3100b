#pragma once
// GradPool: the selective-scan backward's gradients carved from one allocation (selective_scan.cpp).
#include <torch/torch.h>

#include <utility>

namespace mdqn::ops::detail {

// The backward's contiguous gradients, carved one after another from one allocation, each part
// starting on a 16-byte boundary: at RL sizes each torch::empty is about 1.3 us of host time on the
// GPU machines (bench floor row), and there are up to eight. Parts are added first, then allocated.
class GradPool {
 public:
  // A contiguous part of these sizes; with swap_leading its first two dimensions are then exchanged
  // (a population's dB: the kernels write (Bsz, P, N, L), the gradient is (P, Bsz, N, L)), as a
  // permute would, without the view op. Returns the part's index.
  int add(c10::IntArrayRef sizes, bool swap_leading = false) {
    TORCH_INTERNAL_ASSERT(n_ < kMaxParts && sizes.size() <= 4 && (!swap_leading || sizes.size() >= 2));
    Part& q = parts_[n_];
    q.dim = sizes.size();
    int64_t n = 1;
    for (int64_t i = static_cast<int64_t>(q.dim) - 1; i >= 0; --i)
      q.sizes[i] = sizes[i], q.strides[i] = n, n *= sizes[i];
    if (swap_leading) std::swap(q.sizes[0], q.sizes[1]), std::swap(q.strides[0], q.strides[1]);
    q.offset = total_;
    total_ += (n + 3) / 4 * 4;
    return n_++;
  }
  void allocate(const torch::TensorOptions& o) { buf_ = torch::empty({total_}, o); }
  // Each part is its own TensorImpl on the pool's storage, made directly: as_strided goes through the
  // dispatcher and cost more than the torch::empty it would replace (CPU: 489 ns against 413 ns; this
  // 99 ns). The parts share storage but not version counters, as separately allocated tensors would.
  torch::Tensor get(int i) const {
    const Part& q = parts_[i];
    torch::Tensor t =
        at::detail::make_tensor<c10::TensorImpl>(c10::Storage(buf_.storage()), buf_.key_set(), buf_.dtype());
    t.unsafeGetTensorImpl()->set_sizes_and_strides(c10::IntArrayRef(q.sizes, q.dim),
                                                   c10::IntArrayRef(q.strides, q.dim));
    t.unsafeGetTensorImpl()->set_storage_offset(q.offset);
    return t;
  }

 private:
  static constexpr int kMaxParts = 8;
  struct Part {
    size_t dim = 0;
    int64_t sizes[4] = {}, strides[4] = {}, offset = 0;
  };
  Part parts_[kMaxParts];
  int n_ = 0;
  int64_t total_ = 0;
  torch::Tensor buf_;
};

}  // namespace mdqn::ops::detail
