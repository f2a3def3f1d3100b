#pragma once
// Configuration of the DQN agent, the run and the whole experiment (a composition of sections).
// The agent and run sections list their fields once, in visit() (core/agent_config.cpp): the YAML
// decoder and emitter, the docs table and the checks walk that list.
#include <cstdint>
#include <map>
#include <string>

#include "fields/field_visitor.h"
#include "models/model_config.h"
#include "replay/replay_config.h"

namespace mdqn::core {

/// Learner and actor hyperparameters. Defaults: the authors' highway settings (docs/reproducing.md).
struct AgentConfig {
  int64_t sequence_length = 8;     ///< T, observations per state sequence, >= 1
  double gamma = 0.8;              ///< discount, [0, 1]
  std::string optimizer = "adamw"; ///< "adam" or "adamw"
  double lr = 5e-4;                ///< > 0
  double weight_decay = 0.01;      ///< AdamW decoupled weight decay (torch default 0.01)
  bool amsgrad = false;
  double adam_eps = 1e-8;
  int64_t batch_size = 64;         ///< >= 1
  double grad_clip = 0.5;          ///< max global grad norm; 0 disables clipping
  int64_t learning_starts = 200;   ///< env steps of uniform-random actions before any update
  int64_t train_freq = 1;          ///< env steps between update rounds, >= 1
  int64_t gradient_steps = 1;      ///< updates per round, >= 1
  int64_t target_update = 50;      ///< env steps between target syncs, >= 1
  double tau = 1.0;                ///< 1 = hard copy; < 1 = Polyak factor
  bool double_dqn = false;
  double huber_delta = 1.0;        ///< > 0
  double eps_start = 1.0;          ///< epsilon-greedy schedule, linear in env steps
  double eps_end = 0.01;
  int64_t eps_decay_steps = 14000; ///< steps from eps_start to eps_end, >= 1

  void visit(fields::FieldVisitor& v);
};

/// Run-level settings.
struct RunConfig {
  std::string name = "run";        ///< run directory name under out_dir
  std::string out_dir = "results";
  int64_t total_steps = 20000;     ///< env steps, >= 1
  int64_t seed = 0;
  std::string device = "cpu";      ///< "cpu" or "cuda"
  /// Replay each update's forward and backward from a CUDA graph (device cuda only; learner.h).
  bool cuda_graph = false;
  int64_t threads = 1;             ///< intra-op threads (1 is best on 2 cores; performance-notes.md)
  int64_t eval_every = 0;          ///< env steps between greedy evaluations; 0 = only at the end
  int64_t eval_episodes = 5;
  int64_t checkpoint_every = 5000; ///< env steps between checkpoints; 0 = none
  /// Write TensorBoard event files into the run folder as it trains (core/tensorboard_log.h).
  bool tensorboard = true;
  double smoothing = 0.9;          ///< EMA factor of smoothed curves (paper figures)
  int64_t summary_from_step = 0;   ///< summary metrics average episodes ending in (from, to]
  int64_t summary_to_step = 0;     ///< 0 = total_steps
  /// "" trains the network; "random" or "constant:K" acts with that fixed policy and never updates
  /// (baseline rows of the result tables).
  std::string baseline_policy;
  /// Ablation label recorded in summary.json: full, no_per, no_encoder, last_state.
  std::string variant = "full";

  void visit(fields::FieldVisitor& v);
};

/// Environment section: an upstream id plus upstream-named options (validated by the env).
struct EnvSection {
  std::string id = "highway-fast-v0";
  std::map<std::string, std::string> options;  ///< key -> scalar text, e.g. vehicles_count: "20"
};

/// A whole experiment, as written in YAML: run, env, model, replay, agent.
struct ExperimentConfig {
  RunConfig run;
  EnvSection env;
  models::QNetworkConfig model;
  replay::ReplayConfig replay;
  AgentConfig agent;
};

}  // namespace mdqn::core
