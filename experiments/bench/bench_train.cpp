// `mdqn bench train`: DQN updates per second (batch 64, T 8, the highway preset network) for each
// encoder, and end-to-end env steps per second with one update per step; with --vs-python, the
// same update in plain PyTorch (scripts/bench/python_reference_update.py) in the same invocation,
// timed in rounds that alternate with mdqn's. Also the whole trainer's env steps/s with and
// without TensorBoard event files (run.tensorboard), in alternating rounds.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>
#include <sstream>

#include "core/allocator.h"
#include "core/file_tree.h"
#include "core/learner.h"
#include "core/logging.h"
#include "core/schedules.h"
#include "core/sequence_window.h"
#include "core/tensorboard_log.h"
#include "core/trainer.h"
#include "envs/registry.h"
#include "experiments/bench/benchmarks.h"
#include "experiments/bench/python_reference.h"
#include "models/encoders/encoder_kind.h"
#include "replay/population_batch.h"

namespace mdqn::experiments {

namespace {

struct Setup {
  core::ExperimentConfig cfg;
  std::unique_ptr<envs::Env> env;
  std::unique_ptr<core::Learner> learner;
  std::unique_ptr<replay::ReplayBuffer> buffer;
  core::SequenceWindow window{1, 1};
};

std::unique_ptr<Setup> make_setup(const std::string& env_id, const std::string& model) {
  auto s = std::make_unique<Setup>();
  s->cfg.env.id = env_id;
  s->cfg.model.encoder = model;  // every other field: the highway preset defaults
  s->env = envs::make(env_id);
  const auto shape = s->env->observation_shape();
  const int64_t A = s->env->num_actions();
  const int64_t T = s->cfg.agent.sequence_length;
  torch::manual_seed(0);
  models::QNetwork online(s->cfg.model, shape, A, T), target(s->cfg.model, shape, A, T);
  models::copy_parameters(*online, *target);
  s->learner = std::make_unique<core::Learner>(s->cfg.agent, online, target, torch::kCPU);
  s->buffer = std::make_unique<replay::ReplayBuffer>(s->cfg.replay, shape, T, s->cfg.agent.gamma, 0);
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  s->window = core::SequenceWindow(n, T);
  // 2000 random-policy transitions of the real env, so batches hold real sequences.
  std::mt19937_64 rng(0);
  std::uniform_int_distribution<int64_t> act(0, A - 1);
  uint64_t episode = 0;
  auto obs = s->env->reset(episode++);
  s->buffer->begin_episode(obs);
  s->window.reset(obs);
  for (int i = 0; i < 2000; ++i) {
    const auto a = act(rng);
    const auto r = s->env->step(a);
    s->buffer->add(a, r.reward, r.observation, r.terminated, r.truncated);
    if (r.terminated || r.truncated) {
      obs = s->env->reset(episode++);
      s->buffer->begin_episode(obs);
      s->window.reset(obs);
    } else {
      s->window.push(r.observation);
    }
  }
  return s;
}

double rate(int64_t n, const std::function<void()>& fn) {
  const auto t0 = std::chrono::steady_clock::now();
  for (int64_t i = 0; i < n; ++i) fn();
  return static_cast<double>(n) / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

BenchRow rate_row(const std::string& name, int repeats, int64_t n, const std::function<void()>& fn) {
  for (int i = 0; i < 5; ++i) fn();
  std::vector<double> r;
  for (int i = 0; i < repeats; ++i) r.push_back(rate(n, fn));
  return summary_row(name, r, "/s");
}

// The actor's bookkeeping per env step with the network and the env left out: the epsilon schedule,
// the exploration draw, the sequence-window push and the replay add, with an episode boundary every
// 30 steps (highway's length), as core/trainer.cpp's actor does around them. Microseconds per step.
BenchRow actor_overhead_row(Setup& s, int repeats) {
  const core::LinearSchedule epsilon{1.0, 0.05, 10000};
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const std::vector<float> obs = s.env->reset(77);
  s.buffer->begin_episode(obs);
  s.window.reset(obs);
  const int64_t n = 20000;
  int64_t step = 0, explored = 0;
  std::vector<double> us;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (int64_t i = 0; i < n; ++i, ++step) {
      explored += unit(rng) < epsilon.at(step);
      const bool end = step % 30 == 29;
      s.buffer->add(explored % 5, 0.5, obs, false, end);
      if (end) {
        s.buffer->begin_episode(obs);
        s.window.reset(obs);
      } else {
        s.window.push(obs);
      }
    }
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / n);
  }
  return summary_row("actor: per-step overhead, network and env excluded (target < 20 us)", us, "us");
}

// The real trainer (core::train: acting, env, replay, one update per step, metrics.csv) on the
// highway preset for `steps` env steps after learning starts and a short warm-up, timed from then
// on; with run.tensorboard on or off. Env steps/s; `bytes`: the run's event file sizes.
double trainer_rate(const std::string& env_id, const std::string& model, int64_t steps, bool tensorboard,
                    const std::string& dir, double* bytes) {
  core::ExperimentConfig c;
  c.env.id = env_id;
  c.model.encoder = model;
  c.run.tensorboard = tensorboard;
  c.run.eval_every = 0;
  c.run.eval_episodes = 0;
  c.run.checkpoint_every = 0;
  const int64_t start = c.agent.learning_starts + 30, end = start + steps;
  c.run.total_steps = end;
  core::remove_tree(dir);
  std::chrono::steady_clock::time_point t0, t1;
  core::PopulationOptions po;
  po.show_progress = false;
  po.resume = false;
  po.on_step = [&](int64_t step) {
    if (step == start) t0 = std::chrono::steady_clock::now();
    if (step == end) t1 = std::chrono::steady_clock::now();
  };
  core::train_population({{c, dir}}, po);
  if (bytes) {
    *bytes = 0;
    for (const std::string& name : core::list_directory(dir))
      if (name.rfind("events.out.tfevents.", 0) == 0)
        *bytes += static_cast<double>(std::filesystem::file_size(dir + "/" + name));
  }
  core::remove_tree(dir);
  return static_cast<double>(steps) / std::chrono::duration<double>(t1 - t0).count();
}

// Side by side: the trainer with and without event files, rounds alternating (and which goes first
// alternating too), each side's median, and their ratio. The cheapest network (dqn, unless --model)
// has the shortest steps, so the writing's share of a step is largest there.
void tensorboard_rows(const BenchOptions& o, const std::string& env_id, BenchReport& r) {
  const std::string model = o.model.empty() ? "dqn" : o.model;
  // About 2 s a round with dqn; the sequence encoders' steps are 20-40x longer.
  const int64_t steps = o.steps > 0 ? o.steps : (o.quick || model != "dqn") ? 300 : 3000;
  const int rounds = o.quick ? 3 : std::max(3, repeats_or(o, 10) / 2);
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("mdqn-bench-tensorboard-" + std::to_string(::getpid()))).string();
  core::log::set_level(core::log::Level::kWarn);  // the trainer's info lines would bury the table
  std::vector<double> with, without;
  double bytes = 0;
  for (int i = 0; i < rounds; ++i) {
    for (int k = 0; k < 2; ++k) {
      const bool on = (i + k) % 2 == 0;
      (on ? with : without).push_back(trainer_rate(env_id, model, steps, on, dir, on ? &bytes : nullptr));
    }
  }
  const BenchRow a = summary_row(model + ": trainer env steps/s with TensorBoard event files", with, "/s");
  const BenchRow b = summary_row(model + ": trainer env steps/s without (run.tensorboard: false)", without, "/s");
  r.rows.push_back(a);
  r.rows.push_back(b);
  std::ostringstream note;
  note << "trainer rows: core::train, " << steps << " timed env steps after learning starts (1 update/step), "
       << rounds << " rounds per side alternating; event file " << static_cast<int64_t>(bytes) << " bytes for "
       << steps + 230 << " steps (learning_starts 200 + 30 warm-up + timed)";
  r.notes.push_back(note.str());
  const double ratio = a.median / b.median;
  r.ratios.push_back({model + ": trainer env steps/s with / without event files", ratio, ">= 0.97x", ratio >= 0.97});
  // The same from each round's pair (adjacent in time, so a slow spell of the VM hits both sides).
  std::vector<double> pairs;
  for (size_t i = 0; i < with.size(); ++i) pairs.push_back(with[i] / without[i]);
  r.ratios.push_back({model + ": median of the rounds' with / without ratios", median(pairs), "", true});

  // The writing alone, free of the trainer's noise: one episode's event (6 scalars) serialized,
  // framed and written to the file (a flush per 16 events: more often than the trainer's 5 s).
  core::remove_tree(dir);
  std::filesystem::create_directories(dir);
  {
    core::log::RunLog log(dir + "/train.log", "");
    core::TensorBoardLog tb(dir, -1, log);
    core::EpisodeRow row;
    row.episode_length = 30, row.smoothed_td_loss = 0.25, row.epsilon = 0.5, row.beta = 0.7;
    std::vector<double> us;
    int64_t step = 0;
    for (int i = 0; i < rounds; ++i) {
      const int n = 20000;
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < n; ++k) {
        row.step = ++step;
        row.episode_return = row.smoothed_return = 0.001 * k;
        tb.episode(row);
        if (k % 16 == 15) tb.flush(false);
      }
      us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / n);
    }
    tb.close();
    r.rows.push_back(summary_row("TensorBoard: one episode's event (6 scalars) serialized, framed and written", us, "us"));
  }
  core::remove_tree(dir);
}

}  // namespace

std::vector<BenchReport> bench_train(const BenchOptions& o) {
  const std::string env_id = o.env.empty() ? "highway-fast-v0" : o.env;
  std::vector<std::string> kinds = models::encoder_names();
  if (!o.model.empty()) kinds = {o.model};
  BenchReport r;
  r.title = "DQN training throughput on " + env_id + " (batch 64, T 8, highway preset network, 1 thread)";
  r.notes.push_back("allocator: " + core::tune_allocator() + " (the Python reference gets the same via MALLOC_*_)");
  r.notes.push_back("update = online fwd on s_t + target fwd on s_t+1 (FSSR) + Huber*IS + backward + clip + AdamW");
  torch::set_num_threads(1);
  const int repeats = o.quick ? 3 : std::max(3, repeats_or(o, 20) / 4);
  for (const auto& m : kinds) {
    auto s = make_setup(env_id, m);
    if (&m == &kinds.front()) r.rows.push_back(actor_overhead_row(*s, repeats));
    const int64_t n = o.quick ? 10 : (m == "mamba" || m == "transformer" ? 40 : 100);
    // Batches as the trainer samples them: a population batch of one member.
    replay::PopulationBatcher batcher;
    const std::vector<replay::ReplayBuffer*> buffers{s->buffer.get()};
    const int64_t B = s->cfg.agent.batch_size;
    const replay::Batch fixed = batcher.sample(buffers, B, 0.4, torch::kCPU);  // held: the batcher never reuses its blocks
    BenchRow upd = rate_row(m + ": updates/s (fixed batch)", repeats, n, [&] { s->learner->update(fixed); });
    r.rows.push_back(upd);
    r.rows.push_back(rate_row(m + ": sample+update+priorities/s", repeats, n, [&] {
      replay::Batch b = batcher.sample(buffers, B, 0.4, torch::kCPU);
      auto u = s->learner->update(b);
      s->buffer->update_priorities(b.indices, u[0].abs_td);
    }));
    // End to end: greedy action on the window, env step, replay add, one update per step.
    const auto shape = s->env->observation_shape();
    uint64_t episode = 1000;
    r.rows.push_back(rate_row(m + ": env steps/s with 1 update/step", repeats, n, [&] {
      std::vector<int64_t> sh{1, s->window.length()};
      sh.insert(sh.end(), shape.begin(), shape.end());
      int64_t a;
      {
        torch::InferenceMode guard;
        auto t = torch::from_blob(const_cast<float*>(s->window.data().data()), sh, torch::kFloat32);
        a = s->learner->online()->forward(t).argmax(1).item<int64_t>();
      }
      const auto st = s->env->step(a);
      s->buffer->add(a, st.reward, st.observation, st.terminated, st.truncated);
      if (st.terminated || st.truncated) {
        const auto obs = s->env->reset(episode++);
        s->buffer->begin_episode(obs);
        s->window.reset(obs);
      } else {
        s->window.push(st.observation);
      }
      replay::Batch b = batcher.sample(buffers, B, 0.4, torch::kCPU);
      auto u = s->learner->update(b);
      s->buffer->update_priorities(b.indices, u[0].abs_td);
    }));
    if (o.vs_python) {
      // Rounds alternate between the two sides (the VM's speed drifts over minutes), each side's
      // median over its own rounds; the Python process stays alive between its rounds.
      PythonReference py(m);
      const int n_py = o.quick ? 5 : (m == "mamba" ? 20 : static_cast<int>(n));
      std::vector<double> ours, theirs;
      for (int i = 0; i < repeats && py.ok(); ++i) {
        ours.push_back(rate(n, [&] { s->learner->update(fixed); }));
        const double t = py.round(n_py);
        if (t > 0) theirs.push_back(t);
      }
      if (py.ok() && !theirs.empty()) {
        const BenchRow a = summary_row(m + ": mdqn updates/s, rounds alternating with Python", ours, "/s");
        const BenchRow b = summary_row(m + ": Python reference updates/s", theirs, "/s");
        r.rows.push_back(a);
        r.rows.push_back(b);
        const double target = m == "mamba" ? 5.0 : 3.0;
        const double ratio = a.median / b.median;
        std::ostringstream t;
        t << ">= " << target << "x";
        r.ratios.push_back({m + ": mdqn / Python updates/s", ratio, t.str(), ratio >= target});
      } else {
        r.notes.push_back(m + ": " + py.error());
      }
    }
  }
  tensorboard_rows(o, env_id, r);
  return {r};
}

}  // namespace mdqn::experiments
