#pragma once
// What the trainer tests share: a tiny highway-fast-v0 config that trains in about a second through
// the same code path as `mdqn train` and the sweep, and TrainOptions without the progress bar.
#include <cstdint>
#include <string>

#include "core/agent_config.h"
#include "core/trainer.h"
#include "tests/support/file_bytes.h"
#include "models/mamba_block.h"
#include "models/encoders/transformer.h"

namespace mdqn::testing {

/// `steps` env steps of `encoder` at toy sizes: learning from step 50, epsilon over 100 steps, one
/// evaluation episode at the end, no checkpoints. Tests set what they exercise on top of it.
inline core::ExperimentConfig tiny_config(const std::string& encoder, int64_t steps, int64_t seed = 0) {
  core::ExperimentConfig c;
  c.run.total_steps = steps;
  c.run.seed = seed;
  c.run.eval_episodes = 1;
  c.run.checkpoint_every = 0;
  c.model.encoder = encoder;
  c.model.d_model = 32;
  c.model.embedding.hidden = {32};
  c.model.options<mdqn::models::MambaConfig>().d_state = 8;
  c.model.options<mdqn::models::TransformerConfig>().n_heads = 4;
  c.model.options<mdqn::models::TransformerConfig>().n_layers = 1;
  c.agent.sequence_length = 4;
  c.agent.batch_size = 16;
  c.agent.learning_starts = 50;
  c.agent.eps_decay_steps = 100;
  c.replay.capacity = 1000;
  return c;
}

inline core::TrainOptions quiet_options() {
  core::TrainOptions o;
  o.show_progress = false;
  return o;
}

/// Thrown from a TrainOptions hook to stop a run mid-way, as a kill would.
struct Killed {};

}  // namespace mdqn::testing
