// `mdqn bench env [--env ID] [--vs-python]`: C++ env steps per second under a uniform random
// policy (one thread, resets included), and in the same invocation the upstream Python env's
// rate through scripts/bench/upstream_env_sps.py, with the ratio. Wall and thread-CPU rates are
// both reported: on a shared machine the CPU-time ratio is the fairer comparison.
// Then the population actor's env phase: P envs stepped in lockstep on the trainer's WorkerPool
// (one thread each) against the same P envs stepped by one thread, rounds alternating; the ratio
// is how well that env's steps run in parallel (an env that serialises on a lock stays near 1x).
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/worker_pool.h"
#include "envs/numpy_rng/numpy_rng.h"
#include "envs/registry.h"
#include "experiments/bench/benchmarks.h"

namespace mdqn::experiments {

namespace {
namespace fs = std::filesystem;

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct Rates {
  std::vector<double> wall, cpu;
};

// Runs `steps` random-policy steps, resetting with the next seed whenever an episode ends.
void run_steps(envs::Env& env, envs::NumpyRng& rng, uint64_t& seed, int64_t steps) {
  for (int64_t i = 0; i < steps; ++i) {
    const envs::StepResult r = env.step(rng.integers(0, env.num_actions()));
    if (r.terminated || r.truncated) env.reset(seed++);
  }
}

// The repeat count n that makes one sample last about `seconds_per_sample`: n grows 4x from `start`
// until run(n) (its wall seconds) takes a quarter of that or n passes `cap`, then scales linearly.
int64_t calibrated_count(int64_t start, int64_t cap, double seconds_per_sample,
                         const std::function<double(int64_t)>& run) {
  for (int64_t n = start;; n *= 4) {
    const double s = run(n);
    if (s >= seconds_per_sample / 4 || n > cap)
      return std::max<int64_t>(1, static_cast<int64_t>(static_cast<double>(n) * seconds_per_sample / std::max(s, 1e-9)));
  }
}

Rates measure(envs::Env& env, int samples, double seconds_per_sample) {
  envs::NumpyRng rng(0);
  uint64_t seed = 0;
  env.reset(seed++);
  const int64_t block = calibrated_count(16, int64_t{1} << 30, seconds_per_sample, [&](int64_t n) {
    const auto t0 = std::chrono::steady_clock::now();
    run_steps(env, rng, seed, n);
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  });
  Rates r;
  for (int i = 0; i < samples; ++i) {
    const double c0 = thread_cpu_seconds();
    const auto t0 = std::chrono::steady_clock::now();
    run_steps(env, rng, seed, block);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = thread_cpu_seconds() - c0;
    r.wall.push_back(static_cast<double>(block) / std::max(wall, 1e-9));
    r.cpu.push_back(static_cast<double>(block) / std::max(cpu, 1e-9));
  }
  return r;
}

BenchRow rate_row(const std::string& name, const std::vector<double>& v) {
  return summary_row(name, v, "steps/s");
}

// P envs of `id`, each with its own policy stream and reset seeds, stepped one lockstep at a time.
struct Lockstep {
  std::vector<std::unique_ptr<envs::Env>> envs;
  std::vector<envs::NumpyRng> rngs;
  std::vector<uint64_t> seeds;

  Lockstep(const std::string& id, int p) {
    for (int i = 0; i < p; ++i) {
      envs.push_back(envs::make(id));
      rngs.emplace_back(static_cast<uint64_t>(i));
      seeds.push_back(static_cast<uint64_t>(i) << 32);
      envs.back()->reset(seeds.back()++);
    }
  }
  void step(size_t i, int64_t rounds) { run_steps(*envs[i], rngs[i], seeds[i], rounds); }
};

// Aggregate env steps/s of `rounds` lockstep steps of every env: one thread stepping them all in
// turn, or the pool stepping them at once (the population trainer's for_members).
double lockstep_rate(Lockstep& ls, core::WorkerPool* pool, int64_t rounds) {
  const int64_t p = static_cast<int64_t>(ls.envs.size());
  const auto t0 = std::chrono::steady_clock::now();
  for (int64_t r = 0; r < rounds; ++r) {
    if (pool)
      pool->run(p, [&](int64_t i) { ls.step(static_cast<size_t>(i), 1); });
    else
      for (int64_t i = 0; i < p; ++i) ls.step(static_cast<size_t>(i), 1);
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return static_cast<double>(rounds * p) / std::max(s, 1e-9);
}

void add_lockstep_rows(BenchReport& r, const std::string& id, int p, int samples, double seconds_per_sample) {
  Lockstep ls(id, p);
  core::WorkerPool pool(p);
  // Calibrated on the one-thread side, the slower one.
  const int64_t rounds = calibrated_count(4, int64_t{1} << 28, seconds_per_sample, [&](int64_t n) {
    return static_cast<double>(n * p) / lockstep_rate(ls, nullptr, n);
  });
  std::vector<double> one, many, ratios;
  for (int i = 0; i < samples; ++i) {
    one.push_back(lockstep_rate(ls, nullptr, rounds));
    many.push_back(lockstep_rate(ls, &pool, rounds));
    ratios.push_back(many.back() / one.back());
  }
  const std::string n = std::to_string(p);
  r.rows.push_back(rate_row(n + " envs in lockstep, one thread (wall clock, all envs)", one));
  r.rows.push_back(rate_row(n + " envs in lockstep, " + n + " threads (wall clock, all envs)", many));
  r.ratios.push_back({n + " threads / one thread (median of paired rounds; ideal " + n + "x on " + n + " idle cores)",
                      median(ratios), "", true});
}

// --members, else one env per core up to 4 (none on one core).
std::vector<int> lockstep_sizes(const BenchOptions& o) {
  std::vector<int> sizes;
  for (int64_t p : o.members) sizes.push_back(static_cast<int>(p));
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (sizes.empty() && cores >= 2) sizes.push_back(std::min(cores, 4));
  return sizes;
}

// The repository root: $MDQN_ROOT, else the first parent of the working directory or of the
// executable that holds scripts/bench/upstream_env_sps.py.
std::string find_root() {
  if (const char* r = std::getenv("MDQN_ROOT")) return r;
  std::vector<fs::path> starts{fs::current_path()};
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) starts.push_back(exe.parent_path());
  for (fs::path p : starts) {
    for (int up = 0; up < 6 && !p.empty(); ++up, p = p.parent_path()) {
      if (fs::exists(p / "scripts/bench/upstream_env_sps.py")) return p.string();
      if (p == p.root_path()) break;
    }
  }
  return "";
}

double json_number(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\":");
  if (at == std::string::npos) return -1;
  return std::strtod(json.c_str() + at + key.size() + 3, nullptr);
}

struct PythonResult {
  bool ok = false;
  double wall = 0, cpu = 0;
  std::string note;
};

PythonResult run_python(const std::string& id, double seconds) {
  PythonResult res;
  const std::string root = find_root();
  if (root.empty()) {
    res.note = "upstream: scripts/bench/upstream_env_sps.py not found (set MDQN_ROOT)";
    return res;
  }
  const char* py_env = std::getenv("MDQN_PYTHON");
  const std::string python = py_env ? py_env : root + "/.venv/bin/python";
  if (!fs::exists(python)) {
    res.note = "upstream: no Python at " + python + " (run scripts/setup-deps.sh or set MDQN_PYTHON)";
    return res;
  }
  const std::string cmd = "'" + python + "' '" + root + "/scripts/bench/upstream_env_sps.py' --env '" + id +
                          "' --seconds " + std::to_string(seconds) + " 2>/dev/null";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) {
    res.note = "upstream: cannot start " + python;
    return res;
  }
  std::string out;
  char buf[512];
  while (fgets(buf, sizeof buf, pipe)) out += buf;
  const int status = pclose(pipe);
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code != 0) {
    const auto e = out.find("\"error\": \"");
    res.note = "upstream " + id + ": " + (e == std::string::npos ? "failed (exit " + std::to_string(code) + ")"
                                                               : out.substr(e + 10, out.find('"', e + 10) - e - 10));
    return res;
  }
  res.wall = json_number(out, "steps_per_s");
  res.cpu = json_number(out, "steps_per_cpu_s");
  res.ok = res.wall > 0 && res.cpu > 0;
  const auto v = out.find("\"versions\": ");
  res.note = "upstream " + id + ": " + std::to_string(static_cast<int64_t>(json_number(out, "steps"))) + " steps in " +
             std::to_string(json_number(out, "wall_seconds")) + " s" +
             (v == std::string::npos ? "" : ", " + out.substr(v + 12, out.find('}', v) - v - 11));
  return res;
}
}  // namespace

std::vector<BenchReport> bench_env(const BenchOptions& o) {
  const std::vector<std::string> ids = o.env.empty() ? envs::registered_ids() : std::vector<std::string>{o.env};
  std::vector<BenchReport> reports;
  for (const std::string& id : ids) {
    BenchReport r;
    r.title = "env steps/s: " + id + " (uniform random policy, one thread, resets included)";
    auto env = envs::make(id);
    const int samples = o.quick ? 3 : std::max(3, repeats_or(o, 20));
    const Rates cpp = measure(*env, samples, o.quick ? 0.05 : 0.1);
    r.rows.push_back(rate_row("C++ (wall clock)", cpp.wall));
    r.rows.push_back(rate_row("C++ (thread CPU time)", cpp.cpu));
    // Python runs by default when the venv can run it; --vs-python only makes a failure loud.
    const PythonResult py = run_python(id, o.quick ? 3.0 : 10.0);
    r.notes.push_back(py.note);
    if (py.ok) {
      r.rows.push_back({"upstream Python (wall clock)", py.wall, py.wall, py.wall, "steps/s", 1});
      r.rows.push_back({"upstream Python (thread CPU time)", py.cpu, py.cpu, py.cpu, "steps/s", 1});
      const bool has_target = id == "highway-fast-v0";
      const double wall_ratio = median(cpp.wall) / py.wall, cpu_ratio = median(cpp.cpu) / py.cpu;
      r.ratios.push_back({"C++ / upstream (wall clock)", wall_ratio, has_target ? ">= 1000x" : "", !has_target || wall_ratio >= 1000});
      r.ratios.push_back({"C++ / upstream (thread CPU time)", cpu_ratio, has_target ? ">= 1000x" : "", !has_target || cpu_ratio >= 1000});
    } else if (o.vs_python) {
      r.notes.push_back("--vs-python was requested but the upstream run is unavailable (see above)");
    }
    for (int p : lockstep_sizes(o)) add_lockstep_rows(r, id, p, samples, o.quick ? 0.05 : 0.1);
    r.notes.push_back("lockstep rows: " + std::to_string(std::thread::hardware_concurrency()) + " hardware threads");
    reports.push_back(std::move(r));
  }
  return reports;
}

}  // namespace mdqn::experiments
