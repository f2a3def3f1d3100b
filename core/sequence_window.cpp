#include "core/sequence_window.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace mdqn::core {

SequenceWindow::SequenceWindow(int64_t obs_size, int64_t length, bool zero_pad)
    : obs_size_(obs_size), length_(length), zero_pad_(zero_pad) {
  if (obs_size < 1 || length < 1)
    throw std::invalid_argument("SequenceWindow: expected obs_size >= 1 and length >= 1, got " +
                                std::to_string(obs_size) + " and " + std::to_string(length));
  data_.assign(static_cast<size_t>(obs_size * length), 0.0f);
}

void SequenceWindow::check(const std::vector<float>& obs) const {
  if (static_cast<int64_t>(obs.size()) != obs_size_)
    throw std::invalid_argument("SequenceWindow: expected an observation of " + std::to_string(obs_size_) +
                                " floats, got " + std::to_string(obs.size()));
}

void SequenceWindow::reset(const std::vector<float>& first_obs) {
  check(first_obs);
  for (int64_t t = 0; t < length_; ++t) {
    const bool last = t == length_ - 1;
    if (zero_pad_ && !last) std::fill_n(data_.begin() + t * obs_size_, obs_size_, 0.0f);
    else std::copy(first_obs.begin(), first_obs.end(), data_.begin() + t * obs_size_);
  }
}

void SequenceWindow::push(const std::vector<float>& obs) {
  check(obs);
  std::copy(data_.begin() + obs_size_, data_.end(), data_.begin());
  std::copy(obs.begin(), obs.end(), data_.end() - obs_size_);
}

}  // namespace mdqn::core
