#pragma once
// The actor's view: the last T observations, oldest first. At an episode start the window is filled
// by repeating the first observation T times (the authors' padding, same as the replay's default).
//
//   reset(o0):   [o0 o0 o0 o0]
//   push(o1):    [o0 o0 o0 o1]
//   push(o2):    [o0 o0 o1 o2]
#include <cstdint>
#include <vector>

namespace mdqn::core {

class SequenceWindow {
 public:
  /// `obs_size` floats per observation, `length` = T >= 1; `zero_pad` pads with zeros instead.
  SequenceWindow(int64_t obs_size, int64_t length, bool zero_pad = false);
  void reset(const std::vector<float>& first_obs);
  void push(const std::vector<float>& obs);
  /// T * obs_size floats, oldest observation first (contiguous, row-major (T, *obs)).
  const std::vector<float>& data() const { return data_; }
  int64_t length() const { return length_; }

 private:
  void check(const std::vector<float>& obs) const;
  int64_t obs_size_, length_;
  bool zero_pad_;
  std::vector<float> data_;
};

}  // namespace mdqn::core
