// Ring storage of observations and transitions, with sequence reconstruction (see sequence_store.h).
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
  const auto n = static_cast<size_t>(o.capacity);
  obs_ring_.assign(static_cast<size_t>(ring_slots_ * o.obs_bytes), 0);
  first_slots_ = 16;
  first_ring_.assign(static_cast<size_t>(first_slots_ * o.obs_bytes), 0);
  action_.assign(n, 0);
  reward_.assign(n, 0.f);
  return_.assign(n, 0.f);
  bootstrap_.assign(n, 0.f);
  step_.assign(n, 0);
  serial_.assign(n, 0);
  nstep_len_.assign(n, 0);
  flags_.assign(n, 0);
}

ReadyRange SequenceStore::begin_episode(const uint8_t* first_obs) {
  ReadyRange released;
  if (open_ && episode_len_ == 0) {
    // An episode that never got a transition is simply restarted in place.
    std::memcpy(&first_ring_[((episodes_ - 1) % first_slots_) * opt_.obs_bytes], first_obs, opt_.obs_bytes);
    return released;
  }
  if (open_) {
    // Every transition whose n-step window reaches the cut one is (re)computed with the flag set,
    // including the one that was already ready.
    flags_[(added_ - 1) % opt_.capacity] |= kTruncated;
    released = finalize_pending(std::max(added_ - episode_len_, added_ - opt_.n_step), added_);
  }
  const int64_t serial = episodes_;
  // Oldest episode still referenced: the one of the oldest stored transition.
  const int64_t oldest = added_ > 0 ? serial_[std::max<int64_t>(0, added_ - opt_.capacity) % opt_.capacity] : serial;
  if (serial - oldest + 1 > first_slots_) grow_first_ring(serial - oldest + 1);
  std::memcpy(&first_ring_[(serial % first_slots_) * opt_.obs_bytes], first_obs, opt_.obs_bytes);
  ++episodes_;
  episode_len_ = 0;
  open_ = true;
  return released;
}

void SequenceStore::grow_first_ring(int64_t needed) {
  int64_t slots = first_slots_;
  while (slots < needed) slots *= 2;
  std::vector<uint8_t> grown(static_cast<size_t>(slots * opt_.obs_bytes), 0);
  // Every live serial e keeps its o_0: re-place e from e mod old to e mod new.
  const int64_t last = episodes_ - 1;
  for (int64_t e = std::max<int64_t>(0, last - first_slots_ + 1); e <= last; ++e)
    std::memcpy(&grown[(e % slots) * opt_.obs_bytes], &first_ring_[(e % first_slots_) * opt_.obs_bytes],
                opt_.obs_bytes);
  first_ring_.swap(grown);
  first_slots_ = slots;
}

ReadyRange SequenceStore::add(int64_t action, double reward, const uint8_t* next_obs, bool terminated, bool truncated,
                              int64_t* slot) {
  if (!open_)
    throw std::logic_error(episodes_ == 0 ? "ReplayBuffer::add: no episode started; call begin_episode(o_0) first"
                                          : "ReplayBuffer::add: the episode ended (terminated or truncated); call "
                                            "begin_episode(o_0) before adding more transitions");
  const int64_t g = added_;
  const int64_t s = g % opt_.capacity;
  std::memcpy(&obs_ring_[(g % ring_slots_) * opt_.obs_bytes], next_obs, opt_.obs_bytes);
  action_[s] = static_cast<int32_t>(action);
  reward_[s] = static_cast<float>(reward);
  return_[s] = 0.f;
  bootstrap_[s] = 0.f;
  step_[s] = static_cast<int32_t>(episode_len_);
  serial_[s] = episodes_ - 1;
  nstep_len_[s] = 0;
  flags_[s] = static_cast<uint8_t>((terminated ? kTerminated : 0) | (truncated ? kTruncated : 0));
  ++added_;
  ++episode_len_;
  *slot = s;
  const int64_t episode_start = g - (episode_len_ - 1);
  if (terminated || truncated) {
    open_ = false;
    return finalize_pending(std::max(episode_start, g - opt_.n_step + 1), g + 1);
  }
  const int64_t due = g - opt_.n_step + 1;  // its n-th reward has just arrived
  if (due >= episode_start) return finalize_pending(due, due + 1);
  return {};
}

ReadyRange SequenceStore::finalize_pending(int64_t begin, int64_t end) {
  for (int64_t g = begin; g < end; ++g) finalize(g);
  return {begin, end};
}

void SequenceStore::finalize(int64_t g) {
  double ret = 0.0, discount = 1.0;
  int64_t k = 0;
  uint8_t last_flags = 0;
  for (int64_t j = g;; ++j) {
    const int64_t s = j % opt_.capacity;
    ret += discount * reward_[s];
    discount *= opt_.gamma;
    ++k;
    last_flags = flags_[s];
    if ((last_flags & (kTerminated | kTruncated)) || k == opt_.n_step) break;
  }
  double boot = discount;
  if (last_flags & kTerminated)
    boot = 0.0;
  else if ((last_flags & kTruncated) && !opt_.bootstrap_truncated)
    boot = 0.0;
  const int64_t s = g % opt_.capacity;
  return_[s] = static_cast<float>(ret);
  bootstrap_[s] = static_cast<float>(boot);
  nstep_len_[s] = static_cast<int16_t>(k);
  flags_[s] |= kReady;
}

const uint8_t* SequenceStore::obs_ptr(int64_t episode_start, int64_t serial, int64_t i) const {
  if (i == 0) return &first_ring_[(serial % first_slots_) * opt_.obs_bytes];
  return &obs_ring_[((episode_start + i - 1) % ring_slots_) * opt_.obs_bytes];
}

void SequenceStore::write_sequence(int64_t slot, bool next, uint8_t* dst) const {
  const int64_t ob = opt_.obs_bytes;
  const int64_t T = opt_.sequence_length;
  // Global number of the transition in `slot`: the newest g < added_ with g mod N == slot.
  const int64_t g = added_ - 1 - ((added_ - 1 - slot) % opt_.capacity);
  const int64_t t = step_[slot];
  const int64_t episode_start = g - t;
  const int64_t serial = serial_[slot];
  const int64_t j = next ? t + nstep_len_[slot] : t;  // index of the last observation in the episode
  if (window_ == 1) {
    const uint8_t* src = obs_ptr(episode_start, serial, j);
    for (int64_t p = 0; p < T; ++p) std::memcpy(dst + p * ob, src, ob);
    return;
  }
  // Positions 0..pad-1 precede o_0; o_0 itself comes from the first-observation ring; o_1..o_j are
  // consecutive ring slots, copied as one or two runs (a modulo per observation would dominate).
  const int64_t pad = std::max<int64_t>(0, T - 1 - j);
  int64_t p = 0;
  if (pad > 0 && opt_.padding == Padding::kZero) {
    std::memset(dst, 0, pad * ob);
    p = pad;
  }
  const uint8_t* first = obs_ptr(episode_start, serial, 0);
  for (; p <= pad && p < T; ++p) {
    if (p == pad && j - (T - 1) + p > 0) break;  // window starts after o_0
    std::memcpy(dst + p * ob, first, ob);
  }
  if (p >= T) return;
  const int64_t lo = j - (T - 1) + p;  // first observation index >= 1 still to copy
  int64_t count = T - p;
  int64_t ring = (episode_start + lo - 1) % ring_slots_;
  const int64_t run = std::min(count, ring_slots_ - ring);
  std::memcpy(dst + p * ob, &obs_ring_[ring * ob], run * ob);
  count -= run;
  if (count > 0) std::memcpy(dst + (p + run) * ob, obs_ring_.data(), count * ob);
}

size_t SequenceStore::resident_bytes() const {
  return obs_ring_.capacity() + first_ring_.capacity() + action_.capacity() * sizeof(int32_t) +
         (reward_.capacity() + return_.capacity() + bootstrap_.capacity()) * sizeof(float) +
         step_.capacity() * sizeof(int32_t) + serial_.capacity() * sizeof(int64_t) +
         nstep_len_.capacity() * sizeof(int16_t) + flags_.capacity();
}

void SequenceStore::save(BinaryWriter& w) const {
  w.pod(added_);
  w.pod(episodes_);
  w.pod(episode_len_);
  w.pod<uint8_t>(open_ ? 1 : 0);
  w.pod(first_slots_);
  w.vec(obs_ring_);
  w.vec(first_ring_);
  w.vec(action_);
  w.vec(reward_);
  w.vec(return_);
  w.vec(bootstrap_);
  w.vec(step_);
  w.vec(serial_);
  w.vec(nstep_len_);
  w.vec(flags_);
}

void SequenceStore::load(BinaryReader& r) {
  const int64_t n = opt_.capacity;
  added_ = r.pod<int64_t>("transition counter");
  episodes_ = r.pod<int64_t>("episode counter");
  episode_len_ = r.pod<int64_t>("episode length");
  open_ = r.pod<uint8_t>("episode flag") != 0;
  first_slots_ = r.pod<int64_t>("first-observation slots");
  if (added_ < 0 || episodes_ < 0 || episode_len_ < 0 || first_slots_ < 1)
    throw std::runtime_error("replay checkpoint " + r.path() + ": corrupt counters");
  obs_ring_ = r.vec<uint8_t>("observation ring", ring_slots_ * opt_.obs_bytes);
  first_ring_ = r.vec<uint8_t>("first observations", first_slots_ * opt_.obs_bytes);
  action_ = r.vec<int32_t>("actions", n);
  reward_ = r.vec<float>("rewards", n);
  return_ = r.vec<float>("n-step returns", n);
  bootstrap_ = r.vec<float>("bootstrap factors", n);
  step_ = r.vec<int32_t>("episode steps", n);
  serial_ = r.vec<int64_t>("episode serials", n);
  nstep_len_ = r.vec<int16_t>("n-step lengths", n);
  flags_ = r.vec<uint8_t>("flags", n);
}

}  // namespace mdqn::replay
