#pragma once
// Configuration of the replay buffer (storage, sampler, ablation modes). The fields are listed
// once, in visit() (replay_config.cpp): YAML decoding, the docs table and the buffer's constructor
// check walk that list.
#include <cstdint>
#include <string>

#include "fields/field_visitor.h"

namespace mdqn::replay {

struct ReplayConfig {
  int64_t capacity = 10000;          ///< transitions kept, >= 1
  /// "prioritized" (proportional PER over a sum tree) or "uniform" (the no_per ablation).
  std::string sampler = "prioritized";
  /// "sequence": full-state-sequence replay (FSSR); "last_state": keep only the last observation of
  /// each sequence and present it repeated T times (the last_state ablation).
  std::string storage = "sequence";
  /// Episode-start padding of sequences: "repeat" the first observation (authors) or "zero".
  std::string padding = "repeat";
  double alpha = 0.6;                ///< priority exponent, [0, 1]
  double beta0 = 0.4;                ///< initial IS exponent, annealed linearly to 1, [0, 1]
  double priority_eps = 1e-6;        ///< p = (|delta| + eps)^alpha, > 0
  bool clip_priority_td = false;     ///< clip |delta| at 1 before use (authors' LunarLander)
  /// IS weight normalisation: "batch_max" (authors) or "global_max" (min tree, Schaul et al.).
  std::string weight_norm = "batch_max";
  int64_t n_step = 1;                ///< n-step returns, >= 1
  /// Whether a truncated (time-limit) transition bootstraps. The authors treat it as terminal.
  bool bootstrap_truncated = false;
  /// Element type of the stored observations: "float32" (vectors) or "uint8" (pixel frames, values
  /// 0..255; batches then come out as uint8 and the network scales them).
  std::string obs_dtype = "float32";
  /// Also keep the observations in a tensor on the training device and gather batches there, so
  /// that only row numbers cross per sample (the host ring stays: checkpoints read it). Costs the
  /// observation memory once more on that device; on the CPU it is the same gather in host memory.
  bool device_storage = false;

  void visit(fields::FieldVisitor& v);
};

}  // namespace mdqn::replay
