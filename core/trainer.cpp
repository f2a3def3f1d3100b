#include "core/trainer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <thread>

#include "core/checkpoint.h"
#include "core/experiment_config.h"
#include "core/greedy_actor.h"
#include "core/learner.h"
#include "core/logging.h"
#include "core/population_checkpoint.h"
#include "core/population_config.h"
#include "core/progress.h"
#include "core/run_labels.h"
#include "core/run_lock.h"
#include "core/schedules.h"
#include "core/score_metrics.h"
#include "core/sequence_window.h"
#include "core/tensorboard_log.h"
#include "core/worker_pool.h"
#include "envs/registry.h"
#include "replay/population_batch.h"

namespace mdqn::core {

namespace fs = std::filesystem;

namespace {

int64_t numel_of(const std::vector<int64_t>& shape) {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

// A fixed policy that never learns ("random", "constant:K"), or none.
struct Baseline {
  bool random = false;
  int64_t constant = -1;
  bool active() const { return random || constant >= 0; }
};

Baseline parse_baseline(const ExperimentConfig& cfg, int64_t num_actions) {
  Baseline b;
  const std::string& p = cfg.run.baseline_policy;
  if (p.empty()) return b;
  const BaselinePolicy policy = parse_baseline_policy(p);
  b.random = policy.kind == BaselinePolicy::Kind::kRandom;
  b.constant = b.random ? -1 : policy.action;
  if (b.constant >= num_actions)
    throw std::invalid_argument("run.baseline_policy: " + p + " is not an action of " + cfg.env.id +
                                " (expected constant:0.." + std::to_string(num_actions - 1) + ")");
  return b;
}

// One run of the population: its env, replay, window, files and counters.
struct Member {
  const ExperimentConfig* cfg = nullptr;
  std::string dir;
  std::unique_ptr<log::RunLog> log;
  std::unique_ptr<envs::Env> env;
  std::unique_ptr<replay::ReplayBuffer> buffer;
  std::unique_ptr<SequenceWindow> window;
  std::unique_ptr<MetricsCsv> metrics;
  std::unique_ptr<TensorBoardLog> tb;  // the run's event file (run.tensorboard), while it writes
  TrainerState st;
  Baseline baseline;
  bool greedy = false;  // this step's action comes from the network
  int64_t action = 0;
  envs::StepResult result;
  std::string error;    // set when the run stopped early
  bool alive() const { return error.empty(); }
  uint64_t seed() const { return static_cast<uint64_t>(cfg->run.seed); }

  void start_episode() {
    const auto obs = env->reset(episode_seed(seed(), kTrainStream, static_cast<uint64_t>(st.episode)));
    window->reset(obs);
    buffer->begin_episode(obs);
    st.episode_actions.clear();
    st.episode_return = 0;
  }

  // Brings the env back into the episode a checkpoint interrupted: the same reset seed and actions.
  void resume_episode(const std::vector<float>& saved_window) {
    window->reset(env->reset(episode_seed(seed(), kTrainStream, static_cast<uint64_t>(st.episode))));
    double ret = 0;
    bool ended = false;
    for (int64_t a : st.episode_actions) {
      const envs::StepResult r = env->step(a);
      ret += r.reward;
      ended = ended || r.terminated || r.truncated;
      if (!ended) window->push(r.observation);
    }
    if (ended || (!saved_window.empty() && saved_window != window->data()) || ret != st.episode_return)
      throw std::runtime_error(dir + ": resuming episode " + std::to_string(st.episode) + ": " + cfg->env.id +
                               " did not reproduce the interrupted episode from its seed and " +
                               std::to_string(st.episode_actions.size()) +
                               " actions (is the env deterministic?); pass --fresh to start the run over");
  }

  // The env step of this member's action and everything the step changes on the host.
  void step_env() {
    result = env->step(action);
    buffer->add(action, result.reward, result.observation, result.terminated, result.truncated);
    // The actor's next decision sees s_{t+1}: the window advances with the episode (an episode end
    // resets it in start_episode).
    if (!result.terminated && !result.truncated) window->push(result.observation);
    st.episode_return += result.reward;
    st.episode_actions.push_back(action);
  }
};

// `scores` come from the run's whole metrics.csv (core/score_metrics.h), not from `s`: a resumed run
// holds only the episodes since its checkpoint in memory.
RunSummary make_summary(const ExperimentConfig& cfg, const TrainerState& s, const ScoreMetrics& scores) {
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
  set_score_metrics(r.metrics, scores);
  r.wall_seconds = s.wall_seconds;
  return r;
}

// The metrics row of an episode that just ended, and the summary accumulators it feeds.
EpisodeRow finish_episode(Member& m, double eps, double beta, double sps) {
  const ExperimentConfig& c = *m.cfg;
  TrainerState& st = m.st;
  EpisodeRow row;
  row.step = st.step;
  row.episode = st.episode;
  row.episode_return = st.episode_return;
  row.episode_length = static_cast<int64_t>(st.episode_actions.size());
  const double k = c.run.smoothing;
  st.smoothed_return = st.have_smoothed_return ? k * st.smoothed_return + (1 - k) * st.episode_return : st.episode_return;
  st.have_smoothed_return = true;
  row.smoothed_return = st.smoothed_return;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  row.td_loss = st.td_count ? st.td_sum / double(st.td_count) : nan;
  if (st.td_count) {
    st.smoothed_td = st.have_smoothed_td ? k * st.smoothed_td + (1 - k) * row.td_loss : row.td_loss;
    st.have_smoothed_td = true;
  }
  row.smoothed_td_loss = st.have_smoothed_td ? st.smoothed_td : nan;
  row.epsilon = eps;
  row.beta = beta;
  row.sps = sps;
  const int64_t summary_to = c.run.summary_to_step ? c.run.summary_to_step : c.run.total_steps;
  if (st.step > c.run.summary_from_step && st.step <= summary_to) {
    st.summary_return_sum += st.smoothed_return;
    ++st.summary_episodes;
    if (st.have_smoothed_td) {
      st.summary_td_sum += st.smoothed_td;
      ++st.summary_td_episodes;
    }
  }
  st.td_sum = 0;
  st.td_count = 0;
  ++st.episode;
  return row;
}

std::string non_finite_message(const Member& m, const UpdateStats& u) {
  return "non-finite " + u.non_finite + " (TD loss " + std::to_string(u.loss) + ") at step " + std::to_string(m.st.step) +
         ", update " + std::to_string(m.st.updates) + "; the last good checkpoint (if any) is kept in " + m.dir +
         "/checkpoint; try a smaller agent.lr or a grad_clip > 0";
}

// train_population of runs whose directories this process has locked (RunDirLock).
std::vector<PopulationResult> train_locked(const std::vector<PopulationRun>& runs, const PopulationOptions& options) {
  std::vector<PopulationResult> results(runs.size());
  std::vector<size_t> todo;  // indices into runs of the members that train
  for (size_t i = 0; i < runs.size(); ++i) {
    if (fs::exists(fs::path(runs[i].dir) / "summary.json")) {
      log::info("trainer", runs[i].dir + " is complete (summary.json exists); skipping");
      remove_checkpoints(runs[i].dir);
      results[i].skipped = results[i].finished = true;
      results[i].summary.env = runs[i].config.env.id;
    } else {
      todo.push_back(i);
    }
  }
  if (todo.empty()) return results;
  std::vector<ExperimentConfig> configs;
  for (size_t i : todo) configs.push_back(runs[i].config);
  check_population_compatible(configs);
  // Runs resume in lockstep only from a checkpoint step they share: runs whose newest checkpoints
  // differ (a run that stopped early keeps its last good one) train as separate populations, one
  // after the other. Each run's result does not depend on which others share its population.
  if (options.resume) {
    std::map<int64_t, std::vector<size_t>> by_step;
    for (size_t i : todo) {
      const std::vector<CheckpointFolder> f = checkpoint_folders(runs[i].dir);
      by_step[f.empty() ? -1 : f.front().step].push_back(i);
    }
    if (by_step.size() > 1) {
      for (const auto& [step, part] : by_step) {
        std::vector<PopulationRun> sub;
        for (size_t i : part) sub.push_back(runs[i]);
        log::info("trainer", std::to_string(sub.size()) + " run(s) resume from " +
                                 (step < 0 ? std::string("the start") : "step " + std::to_string(step)) +
                                 " as a population of their own");
        const std::vector<PopulationResult> r = train_locked(sub, options);
        for (size_t k = 0; k < part.size(); ++k) results[part[k]] = r[k];
      }
      return results;
    }
  }
  const ExperimentConfig& c0 = configs[0];
  const AgentConfig& a = c0.agent;
  const size_t P = todo.size();

  torch::set_num_threads(static_cast<int>(c0.run.threads));
  const torch::Device device(c0.run.device == "cuda" ? torch::kCUDA : torch::kCPU);
  if (device.is_cuda() && !torch::cuda::is_available())
    throw std::invalid_argument("run.device is 'cuda' but this LibTorch sees no CUDA device");

  std::vector<Member> members(P);
  std::vector<uint64_t> seeds;
  std::vector<double> clips;
  for (size_t m = 0; m < P; ++m) {
    Member& mb = members[m];
    mb.cfg = &configs[m];
    mb.dir = runs[todo[m]].dir;
    mb.log = std::make_unique<log::RunLog>((fs::path(mb.dir) / "train.log").string(), P > 1 ? mb.cfg->run.name : "");
    write_file_atomic((fs::path(mb.dir) / "config.yaml").string(), to_yaml(*mb.cfg));
    mb.env = envs::make(mb.cfg->env.id, mb.cfg->env.options);
    mb.buffer = std::make_unique<replay::ReplayBuffer>(mb.cfg->replay, mb.env->observation_shape(), a.sequence_length,
                                                       a.gamma, mb.seed(), device);
    mb.window = std::make_unique<SequenceWindow>(numel_of(mb.env->observation_shape()), a.sequence_length,
                                                 mb.cfg->replay.padding == "zero");
    mb.st.rng.seed(mb.seed() ^ 0xA5A5A5A5ULL);
    mb.baseline = parse_baseline(*mb.cfg, mb.env->num_actions());
    seeds.push_back(mb.seed());
    clips.push_back(mb.cfg->agent.grad_clip);
  }
  const auto obs_shape = members[0].env->observation_shape();
  const int64_t num_actions = members[0].env->num_actions();

  models::QNetwork online = models::make_population_network(c0.model, obs_shape, num_actions, a.sequence_length, seeds);
  models::QNetwork target(c0.model, obs_shape, num_actions, a.sequence_length, static_cast<int64_t>(P));
  online->to(device);
  target->to(device);
  models::copy_parameters(*online, *target, 1.0);
  Learner learner(a, clips, online, target, device, c0.run.cuda_graph);
  GreedyActor actor(online, device, c0.run.cuda_graph);
  replay::PopulationBatcher batcher;
  // The members' env steps, replay sampling and priority updates run on a thread per core (at most
  // one per member). They never overlap LibTorch's ops, so run.threads (intra-op) does not bound them.
  const int64_t cores = std::max<int64_t>(c0.run.threads, std::thread::hardware_concurrency());
  WorkerPool pool(static_cast<int>(std::min<int64_t>(cores, static_cast<int64_t>(P))));
  const replay::ParallelFor on_pool = [&pool](int64_t n, const std::function<void(int64_t)>& f) { pool.run(n, f); };
  auto for_members = [&pool, P](const std::function<void(int64_t)>& f) { pool.run(static_cast<int64_t>(P), f); };
  auto parts = [&](size_t m, std::vector<float>* window) {
    return CheckpointParts{online, target, &learner.optimizer(), static_cast<int64_t>(m), members[m].buffer.get(), window};
  };

  // Resume every member from the newest checkpoint step they all have, or start them all afresh.
  std::vector<std::string> dirs;
  for (const Member& mb : members) dirs.push_back(mb.dir);
  int64_t resumed_at = -1;
  const std::vector<std::string> folders = options.resume ? common_checkpoint(dirs, &resumed_at) : std::vector<std::string>{};
  for (size_t m = 0; m < P; ++m) {
    Member& mb = members[m];
    const fs::path metrics_path = fs::path(mb.dir) / "metrics.csv";
    if (!folders.empty()) {
      std::vector<float> saved_window;
      read_checkpoint(folders[m], mb.st, parts(m, &saved_window), /*restore_torch_rng=*/m == 0);
      mb.resume_episode(saved_window);
      mb.log->info("trainer", "resuming " + mb.dir + " at step " + std::to_string(mb.st.step));
      MetricsCsv::truncate_after(metrics_path.string(), mb.st.step);
      mb.metrics = std::make_unique<MetricsCsv>(metrics_path.string(), 10.0, MetricsCsv::Start::kContinue);
    } else {
      // Truncated by the open itself, not removed and recreated: nothing can come between.
      mb.metrics = std::make_unique<MetricsCsv>(metrics_path.string(), 10.0, MetricsCsv::Start::kFresh);
      mb.start_episode();
    }
    // Opened (and its header written) now: a folder that takes no event file stops the run here,
    // before the first step. A resumed run starts a new file; the earlier ones are never read.
    if (mb.cfg->run.tensorboard)
      mb.tb = std::make_unique<TensorBoardLog>(mb.dir, folders.empty() ? -1 : mb.st.step, *mb.log);
  }

  const LinearSchedule epsilon{a.eps_start, a.eps_end, a.eps_decay_steps};
  const LinearSchedule beta{c0.replay.beta0, 1.0, c0.run.total_steps};
  const bool baseline = members[0].baseline.active();
  const int64_t total = c0.run.total_steps;
  int64_t step = members[0].st.step;
  const int64_t step0 = step;
  std::vector<int64_t> updates0;  // each member's update count when this process took it up
  for (const Member& mb : members) updates0.push_back(mb.st.updates);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<int64_t> random_action(0, num_actions - 1);
  Progress progress(P == 1 ? "train " + c0.run.name : "train " + std::to_string(P) + " runs (" + c0.run.name + ", ...)",
                    total);
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  std::vector<const ExperimentConfig*> member_configs;
  std::vector<const std::vector<float>*> windows;
  for (const Member& mb : members) windows.push_back(&mb.window->data()), member_configs.push_back(mb.cfg);
  auto any_alive = [&] {
    for (const Member& mb : members)
      if (mb.alive()) return true;
    return false;
  };

  // Phase timing for benchmarks (PopulationOptions::phases): one clock read per phase when asked.
  PhaseSeconds* phases = options.phases;
  auto phase_mark = std::chrono::steady_clock::now();
  auto lap = [&](double PhaseSeconds::*field) {
    if (!phases || step < phases->from_step) return;
    const auto now = std::chrono::steady_clock::now();
    phases->*field += std::chrono::duration<double>(now - phase_mark).count();
    phase_mark = now;
  };

  while (step < total && any_alive()) {
    if (phases) phase_mark = std::chrono::steady_clock::now();
    // ACTOR: uniform actions before learning_starts, then epsilon-greedy on each member's window,
    // every member drawing from its own generator in the single run's order.
    const double eps = epsilon.at(step);
    bool need_network = false;
    for (size_t m = 0; m < P; ++m) {
      Member& mb = members[m];
      if (!mb.alive()) continue;
      if (options.on_act) options.on_act(static_cast<int64_t>(m), step, mb.window->data());
      mb.greedy = false;
      if (mb.baseline.random) mb.action = random_action(mb.st.rng);
      else if (mb.baseline.constant >= 0) mb.action = mb.baseline.constant;
      else if (step < a.learning_starts || unit(mb.st.rng) < eps) mb.action = random_action(mb.st.rng);
      else mb.greedy = need_network = true;
    }
    if (need_network) {
      const std::vector<int64_t> greedy = actor.act(windows);
      for (size_t m = 0; m < P; ++m)
        if (members[m].greedy) members[m].action = greedy[m];
    }
    lap(&PhaseSeconds::act);
    for_members([&](int64_t m) {
      if (members[m].alive()) members[m].step_env();
    });
    lap(&PhaseSeconds::env);
    ++step;
    for (Member& mb : members) mb.st.step = step;

    // LEARNER: FSSR updates every train_freq steps once learning has started.
    bool ready = !baseline && step > a.learning_starts && step % a.train_freq == 0;
    for (const Member& mb : members) ready = ready && mb.buffer->size() >= a.batch_size;
    for (int64_t g = 0; ready && g < a.gradient_steps; ++g) {
      std::vector<replay::ReplayBuffer*> buffers;
      for (Member& mb : members) buffers.push_back(mb.buffer.get());
      replay::Batch batch = batcher.sample(buffers, a.batch_size, beta.at(step), device, on_pool);
      if (options.before_update) options.before_update(online, target, members[0].st.updates);
      lap(&PhaseSeconds::sample);
      const std::vector<UpdateStats> stats = learner.update(batch);
      lap(&PhaseSeconds::update);
      for (size_t m = 0; m < P; ++m) {
        Member& mb = members[m];
        if (!mb.alive() || stats[m].non_finite.empty()) continue;
        // Nothing of this update is kept for the member: its checkpoint on disk predates the fault.
        mb.error = non_finite_message(mb, stats[m]);
        mb.log->error("trainer", mb.cfg->run.name + " stopped: " + mb.error);
        mb.metrics->flush();
        if (mb.tb) mb.tb->close();
      }
      for_members([&](int64_t m) {
        Member& mb = members[m];
        if (!mb.alive()) return;
        const std::vector<int64_t> idx(batch.indices.begin() + m * a.batch_size,
                                       batch.indices.begin() + (m + 1) * a.batch_size);
        mb.buffer->update_priorities(idx, stats[m].abs_td);
        mb.st.td_sum += stats[m].loss;
        ++mb.st.td_count;
        ++mb.st.updates;
        if (mb.tb) mb.tb->add_update(stats[m].loss, stats[m].grad_norm, stats[m].mean_q);
      });
      lap(&PhaseSeconds::priorities);
    }
    if (step % a.target_update == 0) learner.sync_target();

    bool episode_ended = false;
    for (size_t m = 0; m < P; ++m) {
      Member& mb = members[m];
      if (!mb.alive() || (!mb.result.terminated && !mb.result.truncated)) continue;
      episode_ended = true;
      const EpisodeRow row = finish_episode(mb, eps, beta.at(step), static_cast<double>(step - step0) / std::max(elapsed(), 1e-9));
      mb.metrics->append(row);
      if (mb.tb) mb.tb->episode(row);
      if (options.on_episode) options.on_episode(static_cast<int64_t>(m), row);
      mb.start_episode();
    }
    if (step % TensorBoardLog::kPeriodSteps == 0) {
      const double seconds = std::max(elapsed(), 1e-9);
      for (size_t m = 0; m < P; ++m) {
        Member& mb = members[m];
        if (!mb.alive() || !mb.tb) continue;
        mb.tb->period(step, a.lr, static_cast<double>(step - step0) / seconds,
                      baseline ? -1.0 : static_cast<double>(mb.st.updates - updates0[m]) / seconds);
      }
    }
    if (options.on_step) options.on_step(step);

    if (!baseline && c0.run.eval_every > 0 && step % c0.run.eval_every == 0 && step < total) {
      const std::vector<double> returns = evaluate_population(member_configs, actor, online, c0.run.eval_episodes, &pool);
      for (size_t m = 0; m < P; ++m) {
        if (!members[m].alive()) continue;
        members[m].st.last_eval_return = returns[m];
        if (members[m].tb) members[m].tb->eval(step, returns[m]);
        members[m].log->info("trainer", "step " + std::to_string(step) + ": eval return " + std::to_string(returns[m]));
      }
    }
    if (c0.run.checkpoint_every > 0 && step % c0.run.checkpoint_every == 0 && step < total) {
      std::vector<std::string> live_dirs;
      std::vector<TrainerState> snapshots;
      std::vector<std::vector<float>> windows_now;
      std::vector<CheckpointParts> live_parts;
      snapshots.reserve(P), windows_now.reserve(P);
      for (size_t m = 0; m < P; ++m) {
        Member& mb = members[m];
        if (!mb.alive()) continue;
        mb.metrics->flush();
        if (mb.tb) mb.tb->flush(/*sync=*/true);  // every event up to the checkpoint's step is on disk
        live_dirs.push_back(mb.dir);
        snapshots.push_back(mb.st);
        snapshots.back().wall_seconds += elapsed();
        windows_now.push_back(mb.window->data());
        live_parts.push_back(parts(m, &windows_now.back()));
      }
      std::vector<const TrainerState*> states;
      for (const TrainerState& s : snapshots) states.push_back(&s);
      save_population_checkpoint(live_dirs, states, live_parts);
    }
    if (options.show_progress && episode_ended) {
      double sum = 0;
      int64_t n = 0;
      for (const Member& mb : members)
        if (mb.alive() && mb.st.have_smoothed_return) sum += mb.st.smoothed_return, ++n;
      std::ostringstream extra;
      extra.precision(3);
      if (P == 1) extra << "ep " << members[0].st.episode << ", ";
      extra << (P == 1 ? "smoothed return " : "mean smoothed return ") << (n ? sum / double(n) : 0.0) << ", eps " << eps;
      progress.update(step, extra.str());
    }
    lap(&PhaseSeconds::rest);
    if (phases && step > phases->from_step) ++phases->steps;
  }

  // Final evaluation, model and summary of every run that got to the end.
  std::vector<double> final_returns(P, std::numeric_limits<double>::quiet_NaN());
  if (baseline) {
    for (size_t m = 0; m < P; ++m) {
      const Member& mb = members[m];
      std::mt19937_64 eval_rng(mb.seed() + 17);
      final_returns[m] = evaluate_policy(
          *mb.cfg,
          [&](const std::vector<float>&) { return mb.baseline.random ? random_action(eval_rng) : mb.baseline.constant; },
          mb.cfg->run.eval_episodes, mb.seed());
    }
  } else if (any_alive()) {
    final_returns = evaluate_population(member_configs, actor, online, c0.run.eval_episodes, &pool);
  }
  const double wall = elapsed();
  if (options.show_progress) progress.finish(std::to_string(P) + (P == 1 ? " run" : " runs"));
  for (size_t m = 0; m < P; ++m) {
    Member& mb = members[m];
    PopulationResult& res = results[todo[m]];
    mb.metrics->flush();
    if (!mb.alive()) {
      res.error = mb.error;
      continue;
    }
    mb.st.last_eval_return = final_returns[m];
    if (mb.tb) {
      mb.tb->eval(step, final_returns[m]);
      mb.tb->close();
    }
    mb.st.wall_seconds += wall;
    const ScoreMetrics scores = score_metrics_csv((fs::path(mb.dir) / "metrics.csv").string(), mb.cfg->run.total_steps,
                                                  mb.cfg->run.smoothing);
    res.summary = make_summary(*mb.cfg, mb.st, scores);
    torch::save(models::extract_member(*online, static_cast<int64_t>(m)), (fs::path(mb.dir) / "model.pt").string());
    write_file_atomic((fs::path(mb.dir) / "summary.json").string(), res.summary.to_json());
    remove_checkpoints(mb.dir);
    res.finished = true;
    mb.log->info("trainer", "finished " + mb.dir + ": mean smoothed return " +
                                std::to_string(res.summary.metrics.at("mean_smoothed_return")) + ", final eval return " +
                                std::to_string(final_returns[m]));
  }
  return results;
}

}  // namespace

std::vector<PopulationResult> train_population(const std::vector<PopulationRun>& runs, const PopulationOptions& options) {
  if (runs.empty()) throw std::invalid_argument("train_population: no runs");
  // Every run directory is locked before anything in it is read or written, and stays locked until
  // its last file is written: a second process (a sweep rerun while a `mdqn train` of the killed one
  // still runs) stops here with an error naming the directory.
  std::vector<std::unique_ptr<RunDirLock>> locks;
  for (const PopulationRun& run : runs) {
    fs::create_directories(run.dir);
    locks.push_back(std::make_unique<RunDirLock>(run.dir));
  }
  return train_locked(runs, options);
}

RunSummary train(const ExperimentConfig& cfg, const std::string& run_dir, const TrainOptions& options) {
  PopulationOptions o;
  o.resume = options.resume;
  o.show_progress = options.show_progress;
  if (options.on_episode) o.on_episode = [&](int64_t, const EpisodeRow& row) { options.on_episode(row); };
  o.before_update = options.before_update;
  if (options.on_act) o.on_act = [&](int64_t, int64_t step, const std::vector<float>& w) { options.on_act(step, w); };
  const PopulationResult r = train_population({{cfg, run_dir}}, o)[0];
  if (!r.error.empty()) throw std::runtime_error(r.error);
  return r.summary;
}

}  // namespace mdqn::core
