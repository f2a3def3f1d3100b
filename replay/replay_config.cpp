// The field list of the replay section (replay_config.h): the YAML decoder and emitter (core/),
// the docs table and the buffer's constructor check all walk it.
#include "replay/replay_config.h"

namespace mdqn::replay {

void ReplayConfig::visit(fields::FieldVisitor& v) {
  using namespace fields;
  v.field("capacity", capacity, int_range(1, int64_t(1) << 40), "transitions kept");
  v.choice("sampler", sampler, {"prioritized", "uniform"},
           "`prioritized` (proportional PER over a sum tree) or `uniform` (the `no_per` ablation)");
  v.choice("storage", storage, {"sequence", "last_state"},
           "`sequence` (full-state-sequence replay) or `last_state` (ablation: the last observation of each "
           "sequence, presented T times)");
  v.choice("padding", padding, {"repeat", "zero"},
           "episode-start padding of sequences: `repeat` the first observation (authors) or `zero`");
  v.field("alpha", alpha, in_range(0.0, 1.0), "priority exponent: p = (abs(delta) + priority_eps)^alpha");
  v.field("beta0", beta0, in_range(0.0, 1.0), "initial importance-sampling exponent, annealed linearly to 1 over the run");
  v.field("priority_eps", priority_eps, positive(), "added to abs(delta) before the exponent");
  v.field("clip_priority_td", clip_priority_td, "clip abs(delta) at 1 before computing priorities (authors' LunarLander)");
  v.choice("weight_norm", weight_norm, {"batch_max", "global_max"},
           "importance-weight normalisation: by the batch's max (authors) or the buffer's (min tree)");
  v.field("n_step", n_step, int_range(1, 1000), "n-step returns; <= capacity");
  v.field("bootstrap_truncated", bootstrap_truncated,
          "bootstrap through time-limit truncations (the authors treat them as terminal)");
  v.choice("obs_dtype", obs_dtype, {"float32", "uint8"},
           "observation storage: `float32`, or `uint8` for pixel frames (Pong) at a quarter of the memory");
  v.field("device_storage", device_storage,
          "also keep the observations in a tensor on the training device (`run.device`) and gather each batch "
          "there, so only row numbers and the small columns cross per update; costs the observation memory "
          "(about capacity x obs bytes per member) once more on that device, the host ring stays for "
          "checkpoints. With `device: cpu` it is the same gather in host memory (docs/replay.md)");
  v.rule("n_step", n_step <= capacity ? std::string()
                                      : "expected n_step <= capacity (" + std::to_string(capacity) + "), got " +
                                            std::to_string(n_step));
}

}  // namespace mdqn::replay
