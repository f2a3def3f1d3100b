#pragma once
// Observation storage for full-state-sequence replay: every observation is stored once in a ring, and
// the length-T state sequences of any stored transition are rebuilt from it at sample time.
#include <cstdint>
#include <vector>

#include "replay/binary_io.h"

namespace mdqn::replay {

enum class Padding { kRepeat, kZero };

/// Global transition numbers [begin, end) that just became sampleable (their n-step return is known).
struct ReadyRange {
  int64_t begin = 0;
  int64_t end = 0;
};

/// Layout (N = capacity, W = T, or 1 in last_state mode):
///
///   transition slots   g mod N      action, r_t, flags, step t in episode, episode serial, n-step data
///   observation ring   g mod (N+W)  o_{t+1} of transition g (the "next" observation)
///   first observations e mod E      o_0 of episode e (E grows to the number of live episodes)
///
///   episode e:   o_0 ──a_0──> o_1 ──a_1──> o_2 ... o_L       (o_0 in the first-observation ring,
///   transitions:  g0=s        s+1          ...  s+L-1         o_i, i >= 1, at ring slot (s+i-1) mod (N+W))
///
/// s_t of transition g = [o_{t-T+1} .. o_t] of its own episode, positions before o_0 padded with
/// o_0 (repeat) or zeros. Transition g's sequences reach back at most W-1 observations, all newer
/// than transition g-W, so a ring of N+W observations never hands out overwritten data, and the
/// per-transition episode serial keeps every sequence inside one episode. With n-step returns,
/// transition g becomes ready once g+n-1 is stored or its episode has ended.
class SequenceStore {
 public:
  struct Options {
    int64_t capacity = 1;         ///< N transitions, >= n_step
    int64_t obs_bytes = 1;        ///< bytes of one observation
    int64_t sequence_length = 1;  ///< T
    bool last_state = false;      ///< present o_t repeated T times instead of the window
    Padding padding = Padding::kRepeat;
    int64_t n_step = 1;
    double gamma = 0.99;
    bool bootstrap_truncated = false;
  };

  explicit SequenceStore(const Options& o);

  /// Starts an episode with o_0 (obs_bytes bytes). An episode still open with at least one
  /// transition is first closed as truncated (an env reset cut it); the transitions whose n-step
  /// data it changed are returned (some may have been ready already).
  ReadyRange begin_episode(const uint8_t* first_obs);
  /// Stores transition (a_t, r_t, o_{t+1}) of the open episode in slot `*slot` (evicting the
  /// transition stored there). Throws std::logic_error when no episode is open.
  ReadyRange add(int64_t action, double reward, const uint8_t* next_obs, bool terminated, bool truncated,
                 int64_t* slot);

  /// Writes the T x obs_bytes bytes of s_t (next = false) or s_{t+k} (next = true; k = n-step
  /// length) of the transition in `slot`. Precondition: the slot holds a ready transition.
  void write_sequence(int64_t slot, bool next, uint8_t* dst) const;

  int64_t capacity() const { return opt_.capacity; }
  int64_t stored() const { return added_ < opt_.capacity ? added_ : opt_.capacity; }
  int64_t total_added() const { return added_; }
  bool episode_open() const { return open_; }
  int64_t action(int64_t slot) const { return action_[slot]; }
  /// n-step discounted return sum_{i<k} gamma^i r_{t+i}.
  float nstep_return(int64_t slot) const { return return_[slot]; }
  /// gamma^k when the target bootstraps from s_{t+k}, else 0.
  float bootstrap(int64_t slot) const { return bootstrap_[slot]; }
  /// Whether slot holds a stored transition whose n-step data is final.
  bool ready(int64_t slot) const { return slot >= 0 && slot < stored() && (flags_[slot] & kReady); }
  size_t resident_bytes() const;

  void save(BinaryWriter& w) const;
  /// Restores what save() wrote; the options must match (checked by the caller).
  void load(BinaryReader& r);

 private:
  static constexpr uint8_t kTerminated = 1, kTruncated = 2, kReady = 4;

  ReadyRange finalize_pending(int64_t begin, int64_t end);
  void finalize(int64_t g);
  const uint8_t* obs_ptr(int64_t episode_start, int64_t serial, int64_t i) const;
  void grow_first_ring(int64_t needed);

  Options opt_;
  int64_t window_;      // W: T, or 1 in last_state mode
  int64_t ring_slots_;  // N + W
  std::vector<uint8_t> obs_ring_;
  std::vector<uint8_t> first_ring_;
  int64_t first_slots_ = 0;
  // Per transition slot (struct of arrays, kept small: metadata dominates for small vectors).
  std::vector<int32_t> action_;
  std::vector<float> reward_, return_, bootstrap_;
  std::vector<int32_t> step_;       // t: index of the transition within its episode
  std::vector<int64_t> serial_;     // episode serial
  std::vector<int16_t> nstep_len_;  // k <= n_step
  std::vector<uint8_t> flags_;
  int64_t added_ = 0;     // transitions ever added (G)
  int64_t episodes_ = 0;  // episode serials handed out
  int64_t episode_len_ = 0;
  bool open_ = false;
};

}  // namespace mdqn::replay
