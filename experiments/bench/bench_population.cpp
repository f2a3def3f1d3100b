// `mdqn bench population`: aggregate env steps per second of population training with one update
// per env step (the real trainer: envs, acting, replay sampling, updates), for each encoder at
// several population sizes P on highway-fast-v0 with the highway preset network; and, in the same
// invocation, the same P runs as P separate processes running at the same time on the same device,
// released together once all have filled their replay, and the ratio of the two.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "core/file_tree.h"
#include "core/logging.h"
#include "core/trainer.h"
#include "experiments/bench/benchmarks.h"
#include "models/encoders/encoder_kind.h"

extern char** environ;

namespace mdqn::experiments {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Untimed updates before the timed window: the first ones capture the CUDA graphs and initialise
// cuBLAS / cuDNN, a one-off cost of every run that the steady-state throughput must not carry.
constexpr int64_t kWarmupSteps = 30;

// The highway preset (experiments/configs/highway.yaml) with kWarmupSteps + `steps` updates.
core::ExperimentConfig bench_config(const BenchOptions& o, const std::string& model, int64_t seed, int64_t steps) {
  core::ExperimentConfig c;
  c.model.encoder = model;
  c.run.name = model + "-" + std::to_string(seed);
  c.run.seed = seed;
  c.run.device = o.device;
  c.run.cuda_graph = o.graph;
  c.run.threads = o.threads;
  c.run.total_steps = c.agent.learning_starts + kWarmupSteps + steps;
  c.run.eval_every = 0;
  c.run.eval_episodes = 0;
  c.run.checkpoint_every = 0;
  const double clips[3] = {1.0, 0.5, 0.1};
  c.agent.grad_clip = clips[seed % 3];
  return c;
}

struct Timing {
  int64_t steps = 0;
  double seconds = 0;
  core::PhaseSeconds phases;  // of the population side
};

// Trains P runs as one population in a scratch folder and times the steps after learning starts.
// `at_start` runs (untimed) once every run's replay is filled and the first updates are done.
Timing time_population(const BenchOptions& o, const std::string& model, int64_t P, int64_t steps, int64_t seed0,
                       const std::function<void()>& at_start) {
  const std::string scratch = (fs::temp_directory_path() / ("mdqn-bench-population-" + std::to_string(::getpid()) +
                                                            "-" + model + "-" + std::to_string(P)))
                                  .string();
  core::remove_tree(scratch);
  std::vector<core::PopulationRun> runs;
  for (int64_t m = 0; m < P; ++m) {
    const core::ExperimentConfig c = bench_config(o, model, seed0 + m, steps);
    runs.push_back({c, (fs::path(scratch) / c.run.name).string()});
  }
  const int64_t start = runs[0].config.agent.learning_starts + kWarmupSteps, end = runs[0].config.run.total_steps;
  Clock::time_point t0, t1;
  Timing t;
  t.phases.from_step = start;
  core::PopulationOptions opts;
  opts.show_progress = false;
  opts.phases = &t.phases;
  opts.on_step = [&](int64_t step) {
    if (step == start) {
      if (at_start) at_start();
      t0 = Clock::now();
    }
    if (step == end) t1 = Clock::now();
  };
  core::train_population(runs, opts);
  core::remove_tree(scratch);
  t.steps = P * (end - start);
  t.seconds = std::chrono::duration<double>(t1 - t0).count();
  return t;
}

// One child process of the separate-processes side: `mdqn bench population --child ...`, its stdin
// and stdout on pipes.
struct Child {
  pid_t pid = -1;
  FILE* in = nullptr;   // the child's stdin
  FILE* out = nullptr;  // the child's stdout
};

Child spawn_child(const BenchOptions& o, const std::string& model, int64_t seed, int64_t steps) {
  int to_child[2], from_child[2];
  if (::pipe(to_child) != 0 || ::pipe(from_child) != 0) throw std::runtime_error("bench population: pipe failed");
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, to_child[0], STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&fa, from_child[1], STDOUT_FILENO);
  for (int fd : {to_child[0], to_child[1], from_child[0], from_child[1]}) posix_spawn_file_actions_addclose(&fa, fd);
  // One thread each, as `mdqn sweep --population 1` runs them: P processes share the machine's cores.
  std::vector<std::string> args = {"/proc/self/exe", "bench",   "population", "--child",  "--model", model,
                                   "--steps",        std::to_string(steps),   "--device", o.device,  "--threads",
                                   "1",              "--seed",                std::to_string(seed)};
  if (o.graph) args.push_back("--graph");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  Child c;
  const int rc = posix_spawn(&c.pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  ::close(to_child[0]);
  ::close(from_child[1]);
  if (rc != 0) throw std::runtime_error("bench population: cannot start a child process");
  c.in = ::fdopen(to_child[1], "w");
  c.out = ::fdopen(from_child[0], "r");
  return c;
}

std::string read_line(FILE* f) {
  char buf[256];
  if (!std::fgets(buf, sizeof buf, f)) return "";
  std::string s(buf);
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

// P single-run processes at once: each fills its replay, says "ready" and waits; all are released
// together and each reports its own timed steps. Aggregate = total steps / the slowest one's time.
Timing time_separate(const BenchOptions& o, const std::string& model, int64_t P, int64_t steps) {
  std::vector<Child> children;
  for (int64_t m = 0; m < P; ++m) children.push_back(spawn_child(o, model, m, steps));
  bool ok = true;
  for (Child& c : children) ok = read_line(c.out) == "ready" && ok;
  for (Child& c : children) std::fputs("go\n", c.in), std::fflush(c.in);
  Timing t;
  for (Child& c : children) {
    std::istringstream line(read_line(c.out));
    std::string tag;
    Timing one;
    line >> tag >> one.steps >> one.seconds;
    ok = ok && tag == "result";
    t.steps += one.steps;
    t.seconds = std::max(t.seconds, one.seconds);
    std::fclose(c.in);
    std::fclose(c.out);
    int status = 0;
    ::waitpid(c.pid, &status, 0);
    ok = ok && WIFEXITED(status) && WEXITSTATUS(status) == 0;
  }
  if (!ok) throw std::runtime_error("bench population: a separate-process run failed (rerun it alone with --child)");
  return t;
}

}  // namespace

int bench_population_child(const BenchOptions& o) {
  core::log::set_level(core::log::Level::kWarn);
  const Timing t = time_population(o, o.model.empty() ? "dqn" : o.model, 1, o.steps > 0 ? o.steps : 100, o.seed, [] {
    std::cout << "ready" << std::endl;
    std::string go;
    std::getline(std::cin, go);
  });
  std::cout << "result " << t.steps << " " << t.seconds << std::endl;
  return 0;
}

std::vector<BenchReport> bench_population(const BenchOptions& options) {
  BenchOptions o = options;
  const bool cuda = o.device == "cuda";
  // On the CPU one intra-op thread, run.threads' default, as each separate process has: on a shared
  // machine a second thread that waits for a busy core stalls every parallel region.
  if (o.threads < 1) o.threads = cuda ? static_cast<int>(std::max(1u, std::thread::hardware_concurrency())) : 1;
  // The trainer's per-run info lines would bury the table.
  core::log::set_level(core::log::Level::kWarn);
  BenchReport r;
  r.title = std::string("Population training on highway-fast-v0, ") + (cuda ? (o.graph ? "CUDA graph" : "CUDA eager")
                                                                             : "CPU with " + std::to_string(o.threads) +
                                                                                   " thread(s)") +
            ": aggregate env steps/s with one update per step (highway preset network, batch 64, T 8)";
  if (cuda && !torch::cuda::is_available()) {
    r.notes.push_back("no CUDA device: nothing measured");
    return {r};
  }
  std::vector<std::string> kinds = models::encoder_names();
  if (!o.model.empty()) kinds = {o.model};
  std::vector<int64_t> sizes = o.members;
  if (sizes.empty())
    sizes = o.quick ? std::vector<int64_t>{1, 3}
            : cuda  ? std::vector<int64_t>{1, 5, 15, 60}
                    : o.large ? std::vector<int64_t>{1, 5, 15} : std::vector<int64_t>{1, 5};
  const int64_t steps = o.steps > 0 ? o.steps : o.quick ? 20 : cuda ? 300 : o.large ? 60 : 30;
  r.notes.push_back("each row: P runs (seeds 0..P-1, clips 1.0/0.5/0.1) for " + std::to_string(steps) +
                    " timed env steps, each acting, stepping the envs, sampling every run's replay and one update of "
                    "every run; the replay fill (learning_starts = 200) and the first " + std::to_string(kWarmupSteps) +
                    " updates (graph capture, library initialisation) are not timed");
  r.notes.push_back("population: one process with " + std::to_string(o.threads) +
                    " intra-op thread(s) and its envs, replay sampling and priority updates on min(P, " +
                    std::to_string(std::thread::hardware_concurrency()) +
                    " cores) threads; separate: the same P runs as P single-run processes of one thread each "
                    "at the same time on the same device, released together once all have filled their replay; "
                    "aggregate = their steps / the slowest one's time (up to P = " +
                    std::to_string(o.separate_max) + ")");
  // Rounds alternate the two sides, so that a slow spell of the machine hits both; medians.
  const int rounds = o.repeats > 0 ? o.repeats : (o.large && !o.quick) ? 3 : 1;
  for (const std::string& kind : kinds) {
    for (int64_t P : sizes) {
      const bool separate = P <= o.separate_max;
      std::vector<double> pop, sep, ratio;
      core::PhaseSeconds phases;
      for (int i = 0; i < rounds; ++i) {
        const Timing a = time_population(o, kind, P, steps, 0, nullptr);
        pop.push_back(static_cast<double>(a.steps) / a.seconds);
        phases = a.phases;
        if (!separate) continue;
        const Timing b = time_separate(o, kind, P, steps);
        sep.push_back(static_cast<double>(b.steps) / b.seconds);
        ratio.push_back(pop.back() / sep.back());
      }
      const std::string name = kind + ": P = " + std::to_string(P);
      r.rows.push_back(summary_row(name + ", one population", pop, "env steps/s"));
      {
        // Where a population step's time goes (last round), in ms per step.
        const double n = std::max<double>(1.0, static_cast<double>(phases.steps)) / 1000.0;
        std::ostringstream p;
        p.precision(3);
        p << name << ", ms per population step: act " << phases.act / n << ", envs " << phases.env / n << ", sample "
          << phases.sample / n << ", update " << phases.update / n << ", priorities " << phases.priorities / n
          << ", rest " << phases.rest / n;
        r.notes.push_back(p.str());
      }
      if (!separate) continue;
      r.rows.push_back(summary_row(name + ", P separate processes", sep, "env steps/s"));
      r.ratios.push_back({name + ", population / separate processes (median of paired rounds)", median(ratio), "", true});
    }
  }
  core::log::set_level(core::log::Level::kInfo);
  return {r};
}

}  // namespace mdqn::experiments
