// Ring storage of observations and compact transition metadata, with sequence reconstruction
// (see sequence_store.h).
#include "replay/sequence_store.h"

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace mdqn::replay {

SequenceStore::SequenceStore(const Options& o)
    : opt_(o), window_(o.last_state ? 1 : o.sequence_length), ring_slots_(o.capacity + window_) {
  if (o.capacity < 1 || o.obs_bytes < 1 || o.sequence_length < 1 || o.n_step < 1 || o.n_step > o.capacity ||
      o.n_step > 32767)
    throw std::invalid_argument("SequenceStore: invalid options (capacity " + std::to_string(o.capacity) +
                                ", obs_bytes " + std::to_string(o.obs_bytes) + ", T " +
                                std::to_string(o.sequence_length) + ", n_step " + std::to_string(o.n_step) + ")");
  obs_ring_.assign(static_cast<size_t>(ring_slots_ * o.obs_bytes), 0);
  flags_.assign(static_cast<size_t>((ring_slots_ + 1) / 2), 0);
  reward_.assign(static_cast<size_t>(o.capacity), 0.f);
  actions_.assign(static_cast<size_t>(o.capacity), 0);
  first_key_.assign(16, 0);
  first_obs_.assign(static_cast<size_t>(16 * o.obs_bytes), 0);
}

void SequenceStore::set_flags(int64_t g, uint8_t f) {
  const int64_t r = g % ring_slots_;
  const int shift = static_cast<int>(r & 1) * 4;
  flags_[r >> 1] = static_cast<uint8_t>((flags_[r >> 1] & ~(15 << shift)) | ((f & 15) << shift));
}

int64_t SequenceStore::action_at(int64_t slot) const {
  const uint8_t* p = &actions_[static_cast<size_t>(slot * action_width_)];
  if (action_width_ == 1) return *p;
  if (action_width_ == 2) {
    uint16_t v;
    std::memcpy(&v, p, 2);
    return v;
  }
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

void SequenceStore::set_action(int64_t slot, int64_t action) {
  // One byte covers every env here (<= 256 actions); a larger action widens the array once, so no
  // action count has to be configured and nothing is ever truncated.
  const int64_t need = action < 256 ? 1 : action < 65536 ? 2 : 4;
  if (need > action_width_) {
    std::vector<uint8_t> wide(static_cast<size_t>(opt_.capacity * need), 0);
    for (int64_t s = 0; s < opt_.capacity; ++s) {
      const auto v = static_cast<uint32_t>(action_at(s));
      std::memcpy(&wide[static_cast<size_t>(s * need)], &v, static_cast<size_t>(need));  // little-endian
    }
    actions_.swap(wide);
    action_width_ = need;
  }
  const auto v = static_cast<uint32_t>(action);
  std::memcpy(&actions_[static_cast<size_t>(slot * action_width_)], &v, static_cast<size_t>(action_width_));
}

void SequenceStore::push_first(int64_t g0, const uint8_t* obs) {
  // Episodes none of whose transitions is stored any more are dropped: the front entry is dead once
  // the next episode starts at or before the oldest stored transition.
  const int64_t slots = static_cast<int64_t>(first_key_.size());
  const int64_t oldest = std::max<int64_t>(0, added_ - opt_.capacity);
  while (first_count_ >= 2 && first_key_[(first_head_ + 1) % slots] <= oldest) {
    first_head_ = (first_head_ + 1) % slots;
    --first_count_;
  }
  if (first_count_ == slots) {
    // Grow by 1/8 (not 2x): the ring's slack is resident memory, and growth is rare after the fill.
    const int64_t grown = slots + std::max<int64_t>(16, slots / 8);
    std::vector<int64_t> keys(static_cast<size_t>(grown), 0);
    std::vector<uint8_t> data(static_cast<size_t>(grown * opt_.obs_bytes), 0);
    for (int64_t i = 0; i < first_count_; ++i) {
      const int64_t from = (first_head_ + i) % slots;
      keys[i] = first_key_[from];
      std::memcpy(&data[i * opt_.obs_bytes], &first_obs_[from * opt_.obs_bytes], opt_.obs_bytes);
    }
    first_key_.swap(keys);
    first_obs_.swap(data);
    first_head_ = 0;
    ++first_version_;
  }
  const int64_t n = static_cast<int64_t>(first_key_.size());
  const int64_t at = (first_head_ + first_count_) % n;
  first_key_[at] = g0;
  std::memcpy(&first_obs_[at * opt_.obs_bytes], obs, opt_.obs_bytes);
  last_written_ = ring_slots_ + 1 + at;
  ++first_count_;
}

int64_t SequenceStore::first_index(int64_t g0) const {
  // Keys ascend from the head: binary search over the logical positions.
  const int64_t n = static_cast<int64_t>(first_key_.size());
  int64_t lo = 0, hi = first_count_;
  auto at_pos = [&](int64_t pos) { return first_head_ + pos < n ? first_head_ + pos : first_head_ + pos - n; };
  while (lo < hi) {
    const int64_t mid = (lo + hi) / 2;
    if (first_key_[at_pos(mid)] < g0)
      lo = mid + 1;
    else
      hi = mid;
  }
  const int64_t at = at_pos(lo);
  if (lo == first_count_ || first_key_[at] != g0)
    throw std::logic_error("SequenceStore: no first observation for the episode starting at transition " +
                           std::to_string(g0));
  return at;
}

ReadyRange SequenceStore::begin_episode(const uint8_t* first_obs) {
  ReadyRange released;
  if (open_ && episode_len_ == 0) {
    // An episode that never got a transition is simply restarted in place (newest entry).
    const int64_t at = (first_head_ + first_count_ - 1) % static_cast<int64_t>(first_key_.size());
    std::memcpy(&first_obs_[at * opt_.obs_bytes], first_obs, opt_.obs_bytes);
    last_written_ = ring_slots_ + 1 + at;
    return released;
  }
  if (open_) {
    // Every transition whose n-step window reaches the cut one sees the flag when it is sampled;
    // the not yet ready ones become ready now.
    set_flags(added_ - 1, flags(added_ - 1) | kTruncated);
    released = mark_ready(std::max(added_ - episode_len_, added_ - opt_.n_step), added_);
  }
  push_first(added_, first_obs);
  ++episodes_;
  episode_len_ = 0;
  open_ = true;
  return released;
}

ReadyRange SequenceStore::add(int64_t action, double reward, const uint8_t* next_obs, bool terminated, bool truncated,
                              int64_t* slot) {
  if (!open_)
    throw std::logic_error(episodes_ == 0 ? "ReplayBuffer::add: no episode started; call begin_episode(o_0) first"
                                          : "ReplayBuffer::add: the episode ended (terminated or truncated); call "
                                            "begin_episode(o_0) before adding more transitions");
  const int64_t g = added_;
  const int64_t s = g % opt_.capacity;
  last_slot_ = s;
  last_ring_ = g % ring_slots_;
  std::memcpy(&obs_ring_[last_ring_ * opt_.obs_bytes], next_obs, opt_.obs_bytes);
  last_written_ = last_ring_;
  set_action(s, action);
  reward_[s] = static_cast<float>(reward);
  set_flags(g, static_cast<uint8_t>((terminated ? kTerminated : 0) | (truncated ? kTruncated : 0) |
                                    (episode_len_ == 0 ? kFirst : 0)));
  ++added_;
  ++episode_len_;
  *slot = s;
  const int64_t episode_start = g - (episode_len_ - 1);
  if (terminated || truncated) {
    open_ = false;
    return mark_ready(std::max(episode_start, g - opt_.n_step + 1), g + 1);
  }
  const int64_t due = g - opt_.n_step + 1;  // its n-th reward has just arrived
  if (due >= episode_start) return mark_ready(due, due + 1);
  return {};
}

ReadyRange SequenceStore::mark_ready(int64_t begin, int64_t end) {
  for (int64_t g = begin; g < end; ++g) set_flags(g, flags(g) | kReady);
  return {begin, end};
}

bool SequenceStore::ready(int64_t slot) const {
  if (slot < 0 || slot >= stored()) return false;
  int64_t g, r;
  locate(slot, &g, &r);
  return flags_at(r) & kReady;
}

SequenceStore::Row SequenceStore::row_of(int64_t g, int64_t s, int64_t r) const {
  // Same arithmetic (double accumulation, then one float rounding) as storing it at ready time.
  Row row;
  row.action = action_at(s);
  double ret = 0.0, discount = 1.0;
  uint8_t last = 0;
  for (int64_t j = g; j < added_; ++j) {
    ret += discount * static_cast<double>(reward_[s]);
    discount *= opt_.gamma;
    ++row.k;
    last = flags_at(r);
    if ((last & (kTerminated | kTruncated)) || row.k == opt_.n_step) break;
    if (++s == opt_.capacity) s = 0;
    if (++r == ring_slots_) r = 0;
  }
  double boot = discount;
  if (last & kTerminated)
    boot = 0.0;
  else if ((last & kTruncated) && !opt_.bootstrap_truncated)
    boot = 0.0;
  row.ret = static_cast<float>(ret);
  row.bootstrap = static_cast<float>(boot);
  return row;
}

SequenceStore::Row SequenceStore::locate_row(int64_t slot, int64_t* g, int64_t* r, int64_t* t) const {
  locate(slot, g, r);
  const Row row = row_of(*g, slot, *r);
  // t is needed exactly only when t < W (then o_0 or padding enters a window); W stands for "W or
  // more". The flags of g-W+1..g are never overwritten (flag ring of N+W).
  *t = window_;
  for (int64_t i = 0, q = *r; i < window_ && i <= *g; ++i) {
    if (flags_at(q) & kFirst) {
      *t = i;
      break;
    }
    q = q == 0 ? ring_slots_ - 1 : q - 1;
  }
  return row;
}

SequenceStore::Row SequenceStore::write_row(int64_t slot, uint8_t* obs, uint8_t* next) const {
  int64_t g, r, t;
  const Row row = locate_row(slot, &g, &r, &t);
  write_window(window(g, r, t, 0), obs);
  write_window(window(g, r, t, row.k), next);
  return row;
}

SequenceStore::Row SequenceStore::row_sources(int64_t slot, int64_t* obs, int64_t* next) const {
  int64_t g, r, t;
  const Row row = locate_row(slot, &g, &r, &t);
  window_sources(window(g, r, t, 0), obs);
  window_sources(window(g, r, t, row.k), next);
  return row;
}

SequenceStore::Window SequenceStore::window(int64_t g, int64_t r, int64_t t, int64_t m) const {
  // The window ends at o_j, j = t + m. Observation o_i (i >= 1) lies at ring slot g - t + i - 1,
  // which for the window's positions does not depend on t: slot g - 1 + m - (T - 1) + p, i.e. ring
  // position r + that offset (r = g mod (N+W); the offset is within one ring length either way).
  auto wrap = [&](int64_t x) { return x < 0 ? x + ring_slots_ : x >= ring_slots_ ? x - ring_slots_ : x; };
  const int64_t T = opt_.sequence_length;
  const int64_t j = t + m;
  Window w;
  w.g0 = g - t;
  if (window_ == 1) {
    if (j == 0)
      w.firsts = T;
    else
      w.ring = wrap(r - 1 + m);
    return w;
  }
  // Positions 0..pad-1 precede o_0; o_0 itself is at position pad (and before it when repeating).
  const int64_t pad = std::max<int64_t>(0, T - 1 - j);
  if (pad > 0 && opt_.padding == Padding::kZero) w.zeros = pad;
  if (j <= T - 1) w.firsts = pad + 1 - w.zeros;
  const int64_t p = w.zeros + w.firsts;
  if (p < T) w.ring = wrap(r - 1 + m - (T - 1) + p);
  return w;
}

void SequenceStore::write_window(const Window& w, uint8_t* dst) const {
  const int64_t ob = opt_.obs_bytes;
  const int64_t T = opt_.sequence_length;
  std::memset(dst, 0, w.zeros * ob);
  int64_t p = w.zeros;
  if (w.firsts > 0) {
    const uint8_t* first = &first_obs_[first_index(w.g0) * ob];
    for (; p < w.zeros + w.firsts; ++p) std::memcpy(dst + p * ob, first, ob);
  }
  if (p >= T) return;
  const uint8_t* src = &obs_ring_[w.ring * ob];
  if (window_ == 1) {
    for (; p < T; ++p) std::memcpy(dst + p * ob, src, ob);
    return;
  }
  // o_1..o_j are consecutive ring slots, copied as one or two runs (a modulo per observation would
  // dominate).
  int64_t count = T - p;
  const int64_t run = std::min(count, ring_slots_ - w.ring);
  std::memcpy(dst + p * ob, src, run * ob);
  count -= run;
  if (count > 0) std::memcpy(dst + (p + run) * ob, obs_ring_.data(), count * ob);
}

void SequenceStore::window_sources(const Window& w, int64_t* dst) const {
  const int64_t T = opt_.sequence_length;
  int64_t p = 0;
  for (; p < w.zeros; ++p) dst[p] = zero_row();
  if (w.firsts > 0) {
    const int64_t first = ring_slots_ + 1 + first_index(w.g0);
    for (; p < w.zeros + w.firsts; ++p) dst[p] = first;
  }
  const int64_t step = window_ == 1 ? 0 : 1;
  for (int64_t ring = w.ring; p < T; ++p) {
    dst[p] = ring;
    ring += step;
    if (ring == ring_slots_) ring = 0;
  }
}

std::vector<std::pair<std::string, size_t>> SequenceStore::resident_parts() const {
  return {{"observation ring", obs_ring_.capacity()},
          {"first observations (o_0 of live episodes)", first_obs_.capacity()},
          {"first-observation keys", first_key_.capacity() * sizeof(int64_t)},
          {"rewards (float32)", reward_.capacity() * sizeof(float)},
          {"actions", actions_.capacity()},
          {"flags (4 bits)", flags_.capacity()}};
}

void SequenceStore::save(BinaryWriter& w) const {
  w.pod(added_);
  w.pod(episodes_);
  w.pod(episode_len_);
  w.pod<uint8_t>(open_ ? 1 : 0);
  w.pod(action_width_);
  w.vec(obs_ring_);
  w.vec(flags_);
  w.vec(reward_);
  w.vec(actions_);
  // First observations in start order (the ring's layout is not part of the state).
  const int64_t n = static_cast<int64_t>(first_key_.size());
  std::vector<int64_t> keys(static_cast<size_t>(first_count_));
  std::vector<uint8_t> data(static_cast<size_t>(first_count_ * opt_.obs_bytes));
  for (int64_t i = 0; i < first_count_; ++i) {
    const int64_t from = (first_head_ + i) % n;
    keys[i] = first_key_[from];
    std::memcpy(&data[i * opt_.obs_bytes], &first_obs_[from * opt_.obs_bytes], opt_.obs_bytes);
  }
  w.vec(keys);
  w.vec(data);
}

void SequenceStore::load(BinaryReader& r) {
  const int64_t n = opt_.capacity;
  added_ = r.pod<int64_t>("transition counter");
  episodes_ = r.pod<int64_t>("episode counter");
  episode_len_ = r.pod<int64_t>("episode length");
  open_ = r.pod<uint8_t>("episode flag") != 0;
  action_width_ = r.pod<int64_t>("action width");
  last_slot_ = added_ > 0 ? (added_ - 1) % n : 0;
  last_ring_ = added_ > 0 ? (added_ - 1) % ring_slots_ : 0;
  if (added_ < 0 || episodes_ < 0 || episode_len_ < 0 || episode_len_ > added_ ||
      (action_width_ != 1 && action_width_ != 2 && action_width_ != 4))
    throw std::runtime_error("replay checkpoint " + r.path() + ": corrupt counters");
  obs_ring_ = r.vec<uint8_t>("observation ring", ring_slots_ * opt_.obs_bytes);
  flags_ = r.vec<uint8_t>("flags", (ring_slots_ + 1) / 2);
  reward_ = r.vec<float>("rewards", n);
  actions_ = r.vec<uint8_t>("actions", n * action_width_);
  auto keys = r.vec<int64_t>("first-observation keys");
  auto data = r.vec<uint8_t>("first observations", static_cast<int64_t>(keys.size()) * opt_.obs_bytes);
  if ((episodes_ > 0 && keys.empty()) || !std::is_sorted(keys.begin(), keys.end()) ||
      (!keys.empty() && (keys.front() < 0 || keys.back() > added_)))
    throw std::runtime_error("replay checkpoint " + r.path() + ": corrupt first-observation keys");
  first_count_ = static_cast<int64_t>(keys.size());
  first_head_ = 0;
  // Fresh vectors of the exact size (resize() may over-allocate, and the slack would be resident).
  const int64_t slots = std::max<int64_t>(16, first_count_);
  first_key_.assign(static_cast<size_t>(slots), 0);
  first_obs_.assign(static_cast<size_t>(slots * opt_.obs_bytes), 0);
  std::copy(keys.begin(), keys.end(), first_key_.begin());
  std::copy(data.begin(), data.end(), first_obs_.begin());
  ++first_version_;
}

}  // namespace mdqn::replay
