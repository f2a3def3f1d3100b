#include "core/trainer.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/checkpoint.h"
#include "core/experiment_config.h"
#include "core/learner.h"
#include "core/logging.h"
#include "core/progress.h"
#include "core/schedules.h"
#include "core/sequence_window.h"
#include "envs/registry.h"

namespace mdqn::core {

namespace fs = std::filesystem;

uint64_t episode_seed(uint64_t seed, uint64_t stream, uint64_t k) {
  uint64_t z = seed * 0x9E3779B97F4A7C15ULL + stream * 0xD1B54A32D192ED03ULL + k + 1;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return (z ^ (z >> 31)) & ((1ULL << 53) - 1);  // keep seeds exact in JSON and Python
}

namespace {

constexpr uint64_t kTrainStream = 0, kEvalStream = 1;

int64_t numel_of(const std::vector<int64_t>& shape) {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

/// Argmax action of `net` for one sequence: T * obs floats, oldest first, viewed as (1, T, *obs)
/// without a copy (moved to `device` when it is not the CPU).
int64_t greedy_action(models::QNetwork& net, const std::vector<float>& seq, const torch::Device& device) {
  torch::InferenceMode no_autograd;  // no grad and no version counters: the tensors die here
  std::vector<int64_t> shape{1, net->sequence_length()};
  shape.insert(shape.end(), net->obs_shape().begin(), net->obs_shape().end());
  auto t = torch::from_blob(const_cast<float*>(seq.data()), shape, torch::kFloat32);
  return net->forward(device.is_cpu() ? t : t.to(device)).argmax(1).item<int64_t>();
}

models::QNetwork make_network(const ExperimentConfig& cfg, const std::vector<int64_t>& obs_shape, int64_t actions,
                              const torch::Device& device) {
  models::QNetwork net(cfg.model, obs_shape, actions, cfg.agent.sequence_length);
  net->to(device);
  return net;
}

RunSummary make_summary(const ExperimentConfig& cfg, const TrainerState& s) {
  RunSummary r;
  r.env = cfg.env.id;
  r.model = cfg.run.baseline_policy.empty() ? cfg.model.encoder : cfg.run.baseline_policy;
  r.variant = cfg.run.variant;
  r.clip = cfg.agent.grad_clip;
  r.seed = cfg.run.seed;
  r.steps = s.step;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  r.metrics["mean_smoothed_return"] = s.summary_episodes ? s.summary_return_sum / double(s.summary_episodes) : nan;
  r.metrics["mean_smoothed_td_loss"] = s.summary_td_episodes ? s.summary_td_sum / double(s.summary_td_episodes) : nan;
  r.metrics["final_eval_return"] = s.last_eval_return;
  r.metrics["episodes"] = static_cast<double>(s.episode);
  r.metrics["updates"] = static_cast<double>(s.updates);
  r.wall_seconds = s.wall_seconds;
  return r;
}

}  // namespace

double evaluate_policy(const ExperimentConfig& cfg, const std::function<int64_t(const std::vector<float>&)>& policy,
                       int64_t episodes, uint64_t seed) {
  if (episodes <= 0) return std::numeric_limits<double>::quiet_NaN();
  auto env = envs::make(cfg.env.id, cfg.env.options);
  SequenceWindow window(numel_of(env->observation_shape()), cfg.agent.sequence_length, cfg.replay.padding == "zero");
  double total = 0;
  for (int64_t k = 0; k < episodes; ++k) {
    window.reset(env->reset(episode_seed(seed, kEvalStream, static_cast<uint64_t>(k))));
    for (;;) {
      const envs::StepResult r = env->step(policy(window.data()));
      total += r.reward;
      if (r.terminated || r.truncated) break;
      window.push(r.observation);
    }
  }
  return total / static_cast<double>(episodes);
}

double evaluate(const ExperimentConfig& cfg, models::QNetwork& net, int64_t episodes, uint64_t seed,
                const torch::Device& device) {
  const bool was_training = net->is_training();
  net->eval();
  const double mean = evaluate_policy(
      cfg, [&](const std::vector<float>& seq) { return greedy_action(net, seq, device); }, episodes, seed);
  if (was_training) net->train();
  return mean;
}

RunSummary train(const ExperimentConfig& cfg, const std::string& run_dir, const TrainOptions& options) {
  const fs::path dir(run_dir);
  fs::create_directories(dir);
  const fs::path summary_path = dir / "summary.json";
  if (fs::exists(summary_path)) {
    log::info("trainer", run_dir + " is complete (summary.json exists); skipping");
    remove_checkpoints(run_dir);
    RunSummary r;
    r.env = cfg.env.id;
    return r;
  }
  log::open_file((dir / "train.log").string());
  struct CloseLog {
    ~CloseLog() { log::close_file(); }
  } close_log;  // also on exceptions (NaN guard, kill simulation in tests)
  write_file_atomic((dir / "config.yaml").string(), to_yaml(cfg));
  torch::set_num_threads(static_cast<int>(cfg.run.threads));
  torch::manual_seed(static_cast<uint64_t>(cfg.run.seed));
  const torch::Device device(cfg.run.device == "cuda" ? torch::kCUDA : torch::kCPU);
  if (device.is_cuda() && !torch::cuda::is_available())
    throw std::invalid_argument("run.device is 'cuda' but this LibTorch sees no CUDA device");

  auto env = envs::make(cfg.env.id, cfg.env.options);
  const auto obs_shape = env->observation_shape();
  const int64_t num_actions = env->num_actions();
  const AgentConfig& a = cfg.agent;

  models::QNetwork online = make_network(cfg, obs_shape, num_actions, device);
  models::QNetwork target = make_network(cfg, obs_shape, num_actions, device);
  models::copy_parameters(*online, *target, 1.0);
  Learner learner(a, online, target, device, cfg.run.cuda_graph);
  replay::ReplayBuffer buffer(cfg.replay, obs_shape, a.sequence_length, a.gamma, static_cast<uint64_t>(cfg.run.seed));
  const LinearSchedule epsilon{a.eps_start, a.eps_end, a.eps_decay_steps};
  const LinearSchedule beta{cfg.replay.beta0, 1.0, cfg.run.total_steps};

  TrainerState st;
  st.rng.seed(static_cast<uint64_t>(cfg.run.seed) ^ 0xA5A5A5A5ULL);
  const fs::path metrics_path = dir / "metrics.csv";
  if (options.resume && load_checkpoint(run_dir, st, online, target, learner.optimizer(), buffer)) {
    log::info("trainer", "resuming " + run_dir + " at step " + std::to_string(st.step));
    MetricsCsv::truncate_after(metrics_path.string(), st.step);
  } else {
    fs::remove(metrics_path);
  }
  MetricsCsv metrics(metrics_path.string());

  // Checkpoints are taken at episode boundaries, so a resume restarts a fresh episode whose env
  // seed depends only on the episode counter: resumed and uninterrupted runs are identical.
  SequenceWindow window(numel_of(obs_shape), a.sequence_length, cfg.replay.padding == "zero");
  auto start_episode = [&] {
    const auto obs = env->reset(episode_seed(static_cast<uint64_t>(cfg.run.seed), kTrainStream, static_cast<uint64_t>(st.episode)));
    window.reset(obs);
    buffer.begin_episode(obs);
  };
  start_episode();
  double ep_return = 0;
  int64_t ep_len = 0;
  int64_t next_checkpoint = cfg.run.checkpoint_every > 0 ? (st.step / cfg.run.checkpoint_every + 1) * cfg.run.checkpoint_every : -1;
  int64_t next_eval = cfg.run.eval_every > 0 ? (st.step / cfg.run.eval_every + 1) * cfg.run.eval_every : -1;
  const int64_t summary_to = cfg.run.summary_to_step ? cfg.run.summary_to_step : cfg.run.total_steps;
  const bool baseline = !cfg.run.baseline_policy.empty();
  const bool baseline_random = cfg.run.baseline_policy == "random";
  const int64_t baseline_constant =
      cfg.run.baseline_policy.rfind("constant:", 0) == 0 ? std::stoll(cfg.run.baseline_policy.substr(9)) : -1;
  if (baseline_constant >= num_actions)
    throw std::invalid_argument("run.baseline_policy: " + cfg.run.baseline_policy + " is not an action of " + cfg.env.id +
                                " (expected constant:0.." + std::to_string(num_actions - 1) + ")");
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int64_t> random_action(0, num_actions - 1);
  Progress progress("train " + cfg.run.name, cfg.run.total_steps);
  const auto t0 = std::chrono::steady_clock::now();
  const int64_t step0 = st.step;
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };

  while (st.step < cfg.run.total_steps) {
    // ACTOR: uniform actions before learning_starts, then epsilon-greedy on the sequence window.
    const double eps = epsilon.at(st.step);
    if (options.on_act) options.on_act(st.step, window.data());
    int64_t action;
    if (baseline_random) action = random_action(st.rng);
    else if (baseline_constant >= 0) action = baseline_constant;
    else if (st.step < a.learning_starts || unit(st.rng) < eps) action = random_action(st.rng);
    else action = greedy_action(online, window.data(), device);
    const envs::StepResult r = env->step(action);
    buffer.add(action, r.reward, r.observation, r.terminated, r.truncated);
    // The actor's next decision sees s_{t+1}: the window must advance with the episode (an episode
    // end resets it in start_episode below).
    if (!r.terminated && !r.truncated) window.push(r.observation);
    ep_return += r.reward;
    ++ep_len;
    ++st.step;

    // LEARNER: FSSR updates every train_freq steps once learning has started.
    if (!baseline && st.step > a.learning_starts && st.step % a.train_freq == 0 && buffer.size() >= a.batch_size) {
      for (int64_t g = 0; g < a.gradient_steps; ++g) {
        replay::Batch batch = buffer.sample(a.batch_size, beta.at(st.step), device);
        if (options.before_update) options.before_update(online, target, st.updates);
        UpdateStats u = learner.update(batch);
        // Thrown before anything of this update is kept: the checkpoint on disk predates the fault.
        if (!u.non_finite.empty())
          throw std::runtime_error("non-finite " + u.non_finite + " (TD loss " + std::to_string(u.loss) + ") at step " +
                                   std::to_string(st.step) + ", update " + std::to_string(st.updates) +
                                   "; the last good checkpoint (if any) is kept in " + run_dir +
                                   "/checkpoint; try a smaller agent.lr or a grad_clip > 0");
        buffer.update_priorities(batch.indices, u.abs_td);
        st.td_sum += u.loss;
        ++st.td_count;
        ++st.updates;
      }
    }
    if (st.step % a.target_update == 0) learner.sync_target();

    if (r.terminated || r.truncated) {
      EpisodeRow row;
      row.step = st.step;
      row.episode = st.episode;
      row.episode_return = ep_return;
      row.episode_length = ep_len;
      const double k = cfg.run.smoothing;
      st.smoothed_return = st.have_smoothed_return ? k * st.smoothed_return + (1 - k) * ep_return : ep_return;
      st.have_smoothed_return = true;
      row.smoothed_return = st.smoothed_return;
      row.td_loss = st.td_count ? st.td_sum / double(st.td_count) : std::numeric_limits<double>::quiet_NaN();
      if (st.td_count) {
        st.smoothed_td = st.have_smoothed_td ? k * st.smoothed_td + (1 - k) * row.td_loss : row.td_loss;
        st.have_smoothed_td = true;
      }
      row.smoothed_td_loss = st.have_smoothed_td ? st.smoothed_td : std::numeric_limits<double>::quiet_NaN();
      row.epsilon = eps;
      row.beta = beta.at(st.step);
      row.sps = static_cast<double>(st.step - step0) / std::max(elapsed(), 1e-9);
      if (st.step > cfg.run.summary_from_step && st.step <= summary_to) {
        st.summary_return_sum += st.smoothed_return;
        ++st.summary_episodes;
        if (st.have_smoothed_td) {
          st.summary_td_sum += st.smoothed_td;
          ++st.summary_td_episodes;
        }
      }
      metrics.append(row);
      if (options.on_episode) options.on_episode(row);
      st.td_sum = 0;
      st.td_count = 0;
      ++st.episode;
      ep_return = 0;
      ep_len = 0;
      if (next_eval > 0 && st.step >= next_eval) {
        st.last_eval_return = evaluate(cfg, online, cfg.run.eval_episodes, static_cast<uint64_t>(cfg.run.seed), device);
        log::info("trainer", "step " + std::to_string(st.step) + ": eval return " + std::to_string(st.last_eval_return));
        next_eval += cfg.run.eval_every;
      }
      if (next_checkpoint > 0 && st.step >= next_checkpoint && st.step < cfg.run.total_steps) {
        // Between episodes: a resume starts exactly here, with start_episode() below.
        metrics.flush();
        TrainerState snapshot = st;
        snapshot.wall_seconds += elapsed();
        save_checkpoint(run_dir, snapshot, online, target, learner.optimizer(), buffer);
        next_checkpoint += cfg.run.checkpoint_every;
      }
      start_episode();
      if (options.show_progress) {
        std::ostringstream extra;
        extra.precision(3);
        extra << "ep " << st.episode << ", smoothed return " << st.smoothed_return << ", eps " << eps;
        progress.update(st.step, extra.str());
      }
    }
  }
  metrics.flush();
  if (baseline) {
    std::mt19937_64 eval_rng(static_cast<uint64_t>(cfg.run.seed) + 17);
    st.last_eval_return = evaluate_policy(
        cfg, [&](const std::vector<float>&) { return baseline_random ? random_action(eval_rng) : baseline_constant; },
        cfg.run.eval_episodes, static_cast<uint64_t>(cfg.run.seed));
  } else {
    st.last_eval_return = evaluate(cfg, online, cfg.run.eval_episodes, static_cast<uint64_t>(cfg.run.seed), device);
  }
  st.wall_seconds += elapsed();
  if (options.show_progress) progress.finish("final eval return " + std::to_string(st.last_eval_return));
  const RunSummary summary = make_summary(cfg, st);
  torch::save(online, (dir / "model.pt").string());
  write_file_atomic(summary_path.string(), summary.to_json());
  remove_checkpoints(run_dir);
  log::info("trainer", "finished " + run_dir + ": mean smoothed return " +
                           std::to_string(summary.metrics.at("mean_smoothed_return")));
  return summary;
}

}  // namespace mdqn::core
