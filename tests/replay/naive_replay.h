#pragma once
// Test oracle: the authors' replay scheme, storing two full T x obs copies per transition (s_t and
// s_{t+1}, built by an actor-side window), kept FIFO in slots g mod capacity like ReplayBuffer.
#include <cstdint>
#include <deque>
#include <vector>

namespace mdqn::testing {

struct NaiveTransition {
  std::vector<float> state, next_state;  // T * obs_dim each
  int64_t action = 0;
  double reward = 0;
  bool terminated = false, truncated = false;
};

/// What ReplayBuffer should return for one transition.
struct NaiveRow {
  std::vector<float> state, next_state;
  int64_t action = 0;
  double ret = 0, bootstrap = 0;
};

class NaiveReplay {
 public:
  NaiveReplay(int64_t obs_dim, int64_t T, bool zero_padding, bool last_state)
      : dim_(obs_dim), T_(T), zero_(zero_padding), last_state_(last_state) {}

  void begin_episode(const std::vector<float>& o0) {
    // An env reset in the middle of an episode closes it as truncated (ReplayBuffer's rule).
    if (open_ && episode_len_ > 0) history_.back().truncated = true;
    window_.clear();
    for (int64_t i = 0; i + 1 < T_; ++i) window_.push_back(zero_ ? std::vector<float>(dim_, 0.f) : o0);
    window_.push_back(o0);
    open_ = true;
    episode_len_ = 0;
  }

  void add(int64_t a, double r, const std::vector<float>& o1, bool term, bool trunc) {
    NaiveTransition tr;
    tr.state = flatten();
    window_.pop_front();
    window_.push_back(o1);
    tr.next_state = flatten();
    tr.action = a;
    tr.reward = r;
    tr.terminated = term;
    tr.truncated = trunc;
    history_.push_back(tr);
    ++episode_len_;
    if (term || trunc) open_ = false;
  }

  int64_t added() const { return static_cast<int64_t>(history_.size()); }

  /// Expected row of global transition g, with n-step returns; `complete` is false while its n-step
  /// return still waits for future rewards.
  NaiveRow row(int64_t g, int64_t n, double gamma, bool bootstrap_truncated, bool* complete) const {
    NaiveRow out;
    const NaiveTransition& first = history_[g];
    out.state = first.state;
    out.action = first.action;
    double discount = 1.0;
    int64_t j = g;
    *complete = true;
    for (int64_t k = 1;; ++k, ++j) {
      if (j >= added()) {
        *complete = false;
        return out;
      }
      out.ret += discount * history_[j].reward;
      discount *= gamma;
      if (history_[j].terminated || history_[j].truncated || k == n) break;
    }
    const NaiveTransition& last = history_[j];
    out.next_state = last.next_state;
    out.bootstrap = last.terminated ? 0.0 : (last.truncated && !bootstrap_truncated) ? 0.0 : discount;
    if (last_state_) {
      out.state = repeat_last(out.state);
      out.next_state = repeat_last(out.next_state);
    }
    return out;
  }

 private:
  std::vector<float> flatten() const {
    std::vector<float> f;
    for (const auto& o : window_) f.insert(f.end(), o.begin(), o.end());
    return f;
  }
  std::vector<float> repeat_last(const std::vector<float>& seq) const {
    std::vector<float> f;
    for (int64_t p = 0; p < T_; ++p) f.insert(f.end(), seq.end() - dim_, seq.end());
    return f;
  }

  int64_t dim_, T_;
  bool zero_, last_state_;
  std::deque<std::vector<float>> window_;
  std::vector<NaiveTransition> history_;
  bool open_ = false;
  int64_t episode_len_ = 0;
};

}  // namespace mdqn::testing
