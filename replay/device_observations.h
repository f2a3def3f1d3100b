#pragma once
// A copy of a SequenceStore's observations in a tensor on the training device (ReplayConfig::
// device_storage), so that batches are gathered there and only row numbers cross per sample. The
// store's host rows stay the reference: checkpoints and rebuilds read them.
#include <cstdint>
#include <vector>

#include <torch/torch.h>

#include "replay/sequence_store.h"

namespace mdqn::replay {

/// The store's observation rows (numbered as SequenceStore::obs_rows) in a (rows, obs elements)
/// tensor of the observation dtype on `device`: the ring, the zero row, then the first
/// observations with as many spare rows again, so that their ring can grow a while before the
/// tensor must be rebuilt. Rows written on the host are only noted; they reach the device packed
/// (their bytes, then their row numbers) in a host block that one copy carries, usually the
/// sample's own (SourceBlock), and land there with one index_copy_.
///
///   n = prepare(store);  pack(store, host + off);  ...one copy...;  unpack(device_block.narrow(0, off, n));
class DeviceObservations {
 public:
  /// A copy of a fresh store (all zeros), made on the device without a transfer.
  DeviceObservations(const SequenceStore& store, torch::Device device, torch::ScalarType dtype, int64_t obs_elems);

  /// Row `row` was written on the host. Flushes once the noted rows reach 1 MiB (env steps with no
  /// sample, before learning starts).
  void note(const SequenceStore& store, int64_t row);
  /// Does the rare bulk transfers the store's changes need (every first-observation row once the
  /// store renumbered them, the whole copy once they outgrew it), then returns the bytes pack()
  /// writes for the noted rows (0 when none).
  int64_t prepare(const SequenceStore& store);
  /// Writes the noted rows' bytes (padded to 8), then their row numbers, to `dst`.
  void pack(const SequenceStore& store, uint8_t* dst) const;
  /// Applies a pack() that reached device() as `packed` (uint8): one index_copy_. Clears the noted
  /// rows. Nothing may be noted between prepare() and unpack().
  void unpack(const torch::Tensor& packed);
  /// prepare(), pack() into a host block of its own, one copy, unpack().
  void flush(const SequenceStore& store);
  /// Rebuilds the copy from the host rows (after load(), or when the first observations outgrow it).
  void rebuild(const SequenceStore& store);
  /// Writes the rows `rows` (int64 on device(); current once the noted rows are unpacked) into
  /// `out`, a contiguous (rows.numel(), obs elements) tensor of the observation dtype on device().
  void gather_into(const torch::Tensor& rows, torch::Tensor out) const;

  /// The tensor's device, with its index.
  const torch::Device& device() const { return device_; }
  /// Bytes of the tensor (on device()).
  size_t bytes() const;
  /// Host bytes of the list of noted rows.
  size_t noted_bytes() const { return noted_.capacity() * sizeof(int64_t); }

 private:
  int64_t row_bytes() const;
  int64_t packed_data_bytes() const;  // the rows' bytes, padded to 8
  /// Host rows [row0, row0 + count) into the tensor: a blocking copy from pageable memory, for the
  /// rare bulk transfers.
  void upload(const SequenceStore& store, int64_t row0, int64_t count);

  torch::Device device_;
  torch::ScalarType dtype_;
  int64_t obs_elems_;
  int64_t flush_rows_;  // noted rows that trigger a flush
  torch::Tensor rows_;  // (capacity, obs_elems_) on device_
  int64_t version_ = 0;  // store's first_rows_version() the first-observation rows match
  std::vector<int64_t> noted_;
};

}  // namespace mdqn::replay
