// The field lists of the agent and run sections (agent_config.h): the YAML decoder and emitter,
// the docs table (`mdqn config fields`) and the checks all walk these, in this order.
#include "core/agent_config.h"

#include "core/run_labels.h"

namespace mdqn::core {

void AgentConfig::visit(fields::FieldVisitor& v) {
  using namespace fields;
  v.field("sequence_length", sequence_length, int_range(1, 4096), "T, observations per state sequence");
  v.field("gamma", gamma, in_range(0.0, 1.0), "discount");
  v.choice("optimizer", optimizer, {"adam", "adamw"}, "`adamw` (decoupled weight decay) or `adam`");
  v.field("lr", lr, open_range(0.0, 10.0), "learning rate");
  v.field("weight_decay", weight_decay, non_negative(), "AdamW decoupled weight decay (torch default 0.01)");
  v.field("amsgrad", amsgrad, "AMSGrad variant of Adam/AdamW");
  v.field("adam_eps", adam_eps, positive(), "Adam epsilon");
  v.field("batch_size", batch_size, int_range(1, 1 << 20), "sequences per update; <= replay.capacity");
  v.field("grad_clip", grad_clip, non_negative(),
          "max global gradient norm (the sweeps use 0.1, 0.5, 1.0); 0 disables clipping");
  v.field("learning_starts", learning_starts, at_least(0), "env steps with uniform random actions before the first update");
  v.field("train_freq", train_freq, at_least(1), "env steps between update rounds");
  v.field("gradient_steps", gradient_steps, int_range(1, 1024), "updates per round");
  v.field("target_update", target_update, at_least(1), "env steps between target syncs");
  v.field("tau", tau, above_up_to(0.0, 1.0), "target sync factor: 1 hard copy, < 1 Polyak averaging");
  v.field("double_dqn", double_dqn, "Double DQN targets");
  v.field("huber_delta", huber_delta, positive(), "Huber loss threshold");
  v.field("eps_start", eps_start, in_range(0.0, 1.0), "epsilon-greedy schedule, linear in env steps: first value");
  v.field("eps_end", eps_end, in_range(0.0, 1.0), "last value; <= eps_start");
  v.field("eps_decay_steps", eps_decay_steps, at_least(1), "env steps from eps_start to eps_end");
  v.rule("eps_end", eps_end <= eps_start ? std::string()
                                         : "expected eps_end <= eps_start (" + RealRange::fmt(eps_start) + "), got " +
                                               RealRange::fmt(eps_end));
}

void RunConfig::visit(fields::FieldVisitor& v) {
  using namespace fields;
  static const TextRule name_rule{"no `/`, not `.` or `..`", [](const std::string& s) -> std::string {
                                    if (s.empty() || s.find('/') != std::string::npos || s == "." || s == "..")
                                      return "a non-empty name without '/'";
                                    return "";
                                  }};
  static const TextRule path_rule{"non-empty", [](const std::string& s) {
                                    return s.empty() ? std::string("a non-empty path") : std::string();
                                  }};
  static const TextRule baseline_rule{"`''`, `random`, `constant:K`", baseline_policy_problem};
  v.text("name", name, name_rule, "run directory name under out_dir");
  v.text("out_dir", out_dir, path_rule, "parent folder of run directories (`mdqn train --out` overrides)");
  v.field("total_steps", total_steps, int_range(1, int64_t(1) << 40), "env steps");
  v.field("seed", seed, int_range(0, int64_t(1) << 53),
          "base seed: network init, actor RNG, replay RNG, env episode seeds");
  v.choice("device", device, {"cpu", "cuda"}, "training device");
  v.field("cuda_graph", cuda_graph,
          "replay each update's forward and backward from a CUDA graph (needs `device: cuda` and a LibTorch "
          "with CUDA; results as the eager update's; docs/performance.md)");
  v.field("threads", threads, int_range(1, 256),
          "LibTorch intra-op threads (1 is fastest at RL batch sizes on small machines)");
  v.field("eval_every", eval_every, at_least(0), "env steps between greedy evaluations (0: only the final one)");
  v.field("eval_episodes", eval_episodes, int_range(0, 100000), "episodes per evaluation");
  v.field("checkpoint_every", checkpoint_every, at_least(0),
          "env steps between checkpoints (taken at the next episode end; 0: none)");
  v.field("tensorboard", tensorboard,
          "write TensorBoard event files into the run folder as it trains (the scalars below); `false` writes none");
  v.field("smoothing", smoothing, in_range(0.0, 0.999999),
          "EMA factor of the smoothed return and TD loss (the paper's figures) and the TensorBoard smoothing "
          "weight of `late_smoothed_return` and `final_smoothed_return` (docs/statistics.md)");
  v.field("summary_from_step", summary_from_step, at_least(0),
          "per-run score window (from, to]: summary metrics average the episodes ending in it");
  v.field("summary_to_step", summary_to_step, at_least(0), "end of that window; 0 = total_steps");
  v.text("baseline_policy", baseline_policy, baseline_rule,
         "`''` trains the network; `random` or `constant:K` acts with that fixed policy and never updates "
         "(baseline rows of the result tables)");
  v.choice("variant", variant, variant_names(), "ablation label recorded in summary.json");
  v.rule("cuda_graph", !cuda_graph || device == "cuda"
                           ? std::string()
                           : "true needs device: cuda (device is '" + device + "')");
  const int64_t to = summary_to_step ? summary_to_step : total_steps;
  v.rule(summary_to_step ? "summary_to_step" : "summary_from_step",
         summary_from_step < to && to <= total_steps
             ? std::string()
             : "expected 0 <= summary_from_step < summary_to_step <= total_steps (" + std::to_string(total_steps) +
                   "), got window (" + std::to_string(summary_from_step) + ", " + std::to_string(to) + "]");
}

}  // namespace mdqn::core
