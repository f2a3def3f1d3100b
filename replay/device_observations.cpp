// The device copy of a SequenceStore's observations (see device_observations.h).
#include "replay/device_observations.h"

#include <algorithm>
#include <cstring>

namespace mdqn::replay {
namespace {

// Bytes of noted rows that trigger a flush of their own when no sample comes: large enough that a
// flush's launches are amortised, small enough to stay a minor host allocation.
constexpr int64_t kFlushBytes = int64_t(1) << 20;

// Rows of the tensor: the ring, the zero row and twice the host's first-observation rows.
int64_t rows_for(const SequenceStore& s) { return s.zero_row() + 1 + 2 * s.first_slots(); }

}  // namespace

DeviceObservations::DeviceObservations(const SequenceStore& store, torch::Device device, torch::ScalarType dtype,
                                       int64_t obs_elems)
    : device_(device),
      dtype_(dtype),
      obs_elems_(obs_elems),
      flush_rows_(std::max<int64_t>(1, kFlushBytes / store.obs_bytes())),
      version_(store.first_rows_version()) {
  rows_ = torch::zeros({rows_for(store), obs_elems_}, torch::TensorOptions().dtype(dtype_).device(device_));
  device_ = rows_.device();
}

int64_t DeviceObservations::row_bytes() const { return obs_elems_ * static_cast<int64_t>(c10::elementSize(dtype_)); }

int64_t DeviceObservations::packed_data_bytes() const {
  return (static_cast<int64_t>(noted_.size()) * row_bytes() + 7) / 8 * 8;
}

void DeviceObservations::note(const SequenceStore& store, int64_t row) {
  noted_.push_back(row);
  if (static_cast<int64_t>(noted_.size()) >= flush_rows_) flush(store);
}

int64_t DeviceObservations::prepare(const SequenceStore& store) {
  if (store.obs_rows() > rows_.size(0)) {
    rebuild(store);
    return 0;
  }
  if (store.first_rows_version() != version_) {
    // Noted first-observation rows may carry the old numbering; the bulk copy covers them all.
    noted_.erase(std::remove_if(noted_.begin(), noted_.end(), [&](int64_t r) { return r > store.zero_row(); }),
                 noted_.end());
    upload(store, store.zero_row() + 1, store.first_slots());
    version_ = store.first_rows_version();
  }
  if (noted_.empty()) return 0;
  return packed_data_bytes() + static_cast<int64_t>(noted_.size() * sizeof(int64_t));
}

void DeviceObservations::pack(const SequenceStore& store, uint8_t* dst) const {
  // The bytes are read from the store now, so a row written twice since the last flush goes with its
  // latest value (and a row number noted twice writes the same bytes twice, whichever copy wins).
  const int64_t ob = row_bytes();
  for (size_t i = 0; i < noted_.size(); ++i) std::memcpy(dst + static_cast<int64_t>(i) * ob, store.obs_row(noted_[i]), ob);
  std::memcpy(dst + packed_data_bytes(), noted_.data(), noted_.size() * sizeof(int64_t));
}

void DeviceObservations::unpack(const torch::Tensor& packed) {
  const auto n = static_cast<int64_t>(noted_.size());
  if (n == 0) return;
  const int64_t data = packed_data_bytes();
  const torch::Tensor values = packed.narrow(0, 0, n * row_bytes()).view(dtype_).view({n, obs_elems_});
  const torch::Tensor index = packed.narrow(0, data, n * static_cast<int64_t>(sizeof(int64_t))).view(torch::kInt64);
  rows_.index_copy_(0, index, values);
  noted_.clear();
}

void DeviceObservations::flush(const SequenceStore& store) {
  const int64_t bytes = prepare(store);
  if (bytes == 0) return;
  // A fresh block: the asynchronous copy may still read it after this returns, and the pinned
  // caching allocator hands a block out again only once the copies recorded on it have completed.
  const torch::Tensor host =
      torch::empty({bytes}, torch::TensorOptions().dtype(torch::kUInt8).pinned_memory(device_.is_cuda()));
  pack(store, host.data_ptr<uint8_t>());
  unpack(host.to(device_, /*non_blocking=*/true));
}

void DeviceObservations::upload(const SequenceStore& store, int64_t row0, int64_t count) {
  if (count == 0) return;
  // from_blob only reads here: copy_ takes the host rows as its source.
  auto* src = const_cast<uint8_t*>(store.obs_row(row0));
  const torch::Tensor host = torch::from_blob(src, {count * row_bytes()}, torch::kUInt8);
  rows_.narrow(0, row0, count).copy_(host.view(dtype_).view({count, obs_elems_}));
}

void DeviceObservations::rebuild(const SequenceStore& store) {
  noted_.clear();
  // Released before the new tensor is allocated, so that the device never holds both.
  rows_ = torch::Tensor();
  rows_ = torch::empty({rows_for(store), obs_elems_}, torch::TensorOptions().dtype(dtype_).device(device_));
  upload(store, 0, store.zero_row());
  rows_[store.zero_row()].zero_();
  upload(store, store.zero_row() + 1, store.first_slots());
  version_ = store.first_rows_version();
}

void DeviceObservations::gather_into(const torch::Tensor& rows, torch::Tensor out) const {
  at::index_select_out(out, rows_, 0, rows);
}

size_t DeviceObservations::bytes() const { return rows_.defined() ? rows_.storage().nbytes() : 0; }

}  // namespace mdqn::replay
