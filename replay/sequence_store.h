#pragma once
// Observation storage for full-state-sequence replay: every observation is stored once in a ring, and
// the length-T state sequences of any stored transition are rebuilt from it at sample time.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "replay/binary_io.h"

namespace mdqn::replay {

enum class Padding { kRepeat, kZero };

/// Global transition numbers [begin, end) that just became sampleable (their n-step return is known).
struct ReadyRange {
  int64_t begin = 0;
  int64_t end = 0;
};

/// Layout (N = capacity, W = T, or 1 in last_state mode; g = global transition number):
///
///   observation ring   g mod (N+W)  o_{t+1} of transition g (the "next" observation)
///   flags (4 bits)     g mod (N+W)  terminated, truncated, first step of its episode, ready
///   rewards (float32)  g mod N      r_t
///   actions            g mod N      a_t in 1, 2 or 4 bytes (widened once when a larger action arrives)
///   first observations              o_0 of every live episode, keyed by its first transition g0
///
///   episode e:   o_0 ──a_0──> o_1 ──a_1──> o_2 ... o_L       (o_0 in the first-observation ring,
///   transitions:  g0          g0+1         ...  g0+L-1        o_i, i >= 1, at ring slot (g0+i-1) mod (N+W))
///
/// Metadata is kept minimal because for 100-byte vectors it would otherwise rival the observations:
/// the step t within the episode is found by scanning the "first step" flags back at most W-1
/// transitions (only t < W changes a sequence), and the n-step return, bootstrap factor and length
/// are recomputed from rewards and flags when a row is sampled (at most n reads, bit-identical to
/// computing them once). s_t of transition g = [o_{t-T+1} .. o_t] of its own episode, positions
/// before o_0 padded with o_0 (repeat) or zeros. Transition g's sequences reach back at most W-1
/// observations (and flags), all newer than transition g-W, so rings of N+W never hand out
/// overwritten data. With n-step returns, transition g becomes ready once g+n-1 is stored or its
/// episode has ended.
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

  /// What a sampled row carries besides its sequences.
  struct Row {
    int64_t action = 0;
    float ret = 0.f;        ///< n-step discounted return sum_{i<k} gamma^i r_{t+i}
    float bootstrap = 0.f;  ///< gamma^k when the target bootstraps from s_{t+k}, else 0
    int64_t k = 0;          ///< n-step length (< n when the episode ends first)
  };

  explicit SequenceStore(const Options& o);

  /// Starts an episode with o_0 (obs_bytes bytes). An episode still open with at least one
  /// transition is first closed as truncated (an env reset cut it); the transitions whose n-step
  /// data it changed are returned (some may have been ready already).
  ReadyRange begin_episode(const uint8_t* first_obs);
  /// Stores transition (a_t, r_t, o_{t+1}) of the open episode in slot `*slot` (evicting the
  /// transition stored there). action in [0, 2^31). Throws std::logic_error when no episode is open.
  ReadyRange add(int64_t action, double reward, const uint8_t* next_obs, bool terminated, bool truncated,
                 int64_t* slot);

  /// Writes the T x obs_bytes bytes of s_t to `obs` and of s_{t+k} to `next` for the transition in
  /// `slot`, and returns its row data. Precondition: the slot holds a ready transition.
  Row write_row(int64_t slot, uint8_t* obs, uint8_t* next) const;
  /// write_row() with, instead of the bytes, the observation row (see obs_rows()) of each of the T
  /// positions of s_t in `obs` and of s_{t+k} in `next`.
  Row row_sources(int64_t slot, int64_t* obs, int64_t* next) const;

  /// Observation rows: one numbering of every stored observation, for a copy kept elsewhere (the
  /// device copy, replay/device_observations.h). Rows [0, N+W) are the ring positions, row N+W
  /// stands for zeros (zero padding; it is stored nowhere) and row N+W+1+i is entry i of the
  /// first-observation ring. The rows of each part are contiguous in host memory (obs_row()).
  int64_t obs_rows() const { return ring_slots_ + 1 + first_slots(); }
  int64_t zero_row() const { return ring_slots_; }
  int64_t first_slots() const { return static_cast<int64_t>(first_key_.size()); }
  /// Host bytes of a row other than the zero row.
  const uint8_t* obs_row(int64_t row) const {
    return row < ring_slots_ ? &obs_ring_[row * opt_.obs_bytes] : &first_obs_[(row - ring_slots_ - 1) * opt_.obs_bytes];
  }
  /// The row the last begin_episode() or add() wrote its observation to.
  int64_t last_written_row() const { return last_written_; }
  /// Changes whenever the first-observation rows are renumbered (their ring grew, or load()); a copy
  /// of them made before is stale then.
  int64_t first_rows_version() const { return first_version_; }
  int64_t obs_bytes() const { return opt_.obs_bytes; }

  int64_t capacity() const { return opt_.capacity; }
  int64_t stored() const { return added_ < opt_.capacity ? added_ : opt_.capacity; }
  int64_t total_added() const { return added_; }
  bool episode_open() const { return open_; }
  /// Whether slot holds a stored transition whose n-step data is final.
  bool ready(int64_t slot) const;
  /// Bytes held, per container (capacity() x element size), so the sum cannot drift from reality.
  std::vector<std::pair<std::string, size_t>> resident_parts() const;

  void save(BinaryWriter& w) const;
  /// Restores what save() wrote; the options must match (checked by the caller).
  void load(BinaryReader& r);

 private:
  static constexpr uint8_t kTerminated = 1, kTruncated = 2, kFirst = 4, kReady = 8;

  uint8_t flags(int64_t g) const { return flags_at(g % ring_slots_); }
  /// By ring position r = g mod (N+W): the sampling loops step r themselves (a 64-bit modulo per
  /// flag read was a measurable share of a 64-row batch).
  uint8_t flags_at(int64_t r) const { return static_cast<uint8_t>((flags_[r >> 1] >> ((r & 1) * 4)) & 15); }
  void set_flags(int64_t g, uint8_t f);
  /// Global number g and ring position r of the transition in `slot`, from the cursors of the
  /// newest transition without a division (five 64-bit modulos per sampled row were measurable).
  void locate(int64_t slot, int64_t* g, int64_t* r) const {
    int64_t d = last_slot_ - slot;
    if (d < 0) d += opt_.capacity;
    *g = added_ - 1 - d;
    *r = last_ring_ - d;
    if (*r < 0) *r += ring_slots_;
  }
  int64_t action_at(int64_t slot) const;
  void set_action(int64_t slot, int64_t action);
  ReadyRange mark_ready(int64_t begin, int64_t end);
  Row row_of(int64_t g, int64_t s, int64_t r) const;
  /// The T positions of a window, in order: `zeros` rows of zeros, `firsts` copies of o_0 of the
  /// episode whose first transition is g0, then ring positions from `ring` on (consecutive and
  /// wrapping; all `ring` itself in last_state mode).
  struct Window {
    int64_t zeros = 0, firsts = 0, g0 = 0, ring = 0;
  };
  /// Transition number g, ring position r and step t (capped at W) of the transition in `slot`, with
  /// its row data.
  Row locate_row(int64_t slot, int64_t* g, int64_t* r, int64_t* t) const;
  /// The window ending m observations after o_t of transition g (ring position r, step t).
  Window window(int64_t g, int64_t r, int64_t t, int64_t m) const;
  void write_window(const Window& w, uint8_t* dst) const;
  void window_sources(const Window& w, int64_t* dst) const;
  /// Index of the episode's entry in the first-observation ring, by its first transition g0.
  int64_t first_index(int64_t g0) const;
  void push_first(int64_t g0, const uint8_t* obs);

  Options opt_;
  int64_t window_;      // W: T, or 1 in last_state mode
  int64_t ring_slots_;  // N + W
  std::vector<uint8_t> obs_ring_;
  std::vector<uint8_t> flags_;  // two 4-bit flag sets per byte
  std::vector<float> reward_;
  std::vector<uint8_t> actions_;  // action_width_ bytes per slot
  int64_t action_width_ = 1;
  // First observations: a ring of live episodes in start order (keys ascending from first_head_).
  std::vector<uint8_t> first_obs_;
  std::vector<int64_t> first_key_;
  int64_t first_head_ = 0, first_count_ = 0;
  int64_t added_ = 0;     // transitions ever added (G)
  int64_t last_slot_ = 0, last_ring_ = 0;  // (added_ - 1) mod N and mod (N+W)
  int64_t episodes_ = 0;  // episodes ever begun
  int64_t episode_len_ = 0;
  bool open_ = false;
  int64_t last_written_ = 0;   // see last_written_row()
  int64_t first_version_ = 0;  // see first_rows_version()
};

}  // namespace mdqn::replay
