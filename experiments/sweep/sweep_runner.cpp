#include "experiments/sweep/sweep_runner.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <vector>

#include "core/checkpoint.h"
#include "core/logging.h"
#include "core/progress.h"
#include "core/run_files.h"
#include "experiments/sweep/populations.h"
#include "experiments/sweep/run_markers.h"

extern char** environ;

namespace mdqn::experiments {

namespace fs = std::filesystem;

namespace {
// A SIGTERM, SIGINT or SIGHUP of the sweep stops its `mdqn train` children before the sweep ends,
// so that a `kill` of the sweep's pid alone leaves no run training on into a directory that the
// rerun's process will use. The handler passes the signal on to every child (kill() is
// async-signal-safe; the slots are sized before it is installed and hold 0 or a pid), the loop
// below waits for all of them, and the sweep then ends by the signal. A SIGKILL cannot be passed
// on: for it each child asks the kernel to stop it when the sweep exits (--stop-with-parent).
volatile std::sig_atomic_t g_stop_signal = 0;
volatile std::sig_atomic_t* g_children = nullptr;
size_t g_child_slots = 0;

void forward_stop_signal(int sig) {
  g_stop_signal = sig;  // first, so that a child spawned after the scan below is stopped by the loop
  for (size_t i = 0; i < g_child_slots; ++i)
    if (const pid_t pid = static_cast<pid_t>(g_children[i]); pid > 0) ::kill(pid, sig);
}

constexpr int kStopSignals[] = {SIGTERM, SIGINT, SIGHUP};

// Installs forward_stop_signal for the sweep's lifetime (not where a signal is ignored, as under
// nohup) and restores the previous handlers.
class StopSignals {
 public:
  explicit StopSignals(size_t slots) : slots_(new volatile std::sig_atomic_t[slots]()), n_(slots) {
    g_stop_signal = 0;
    g_children = slots_.get();
    g_child_slots = n_;
    for (size_t i = 0; i < std::size(kStopSignals); ++i) {
      struct sigaction now {};
      ::sigaction(kStopSignals[i], nullptr, &old_[i]);
      if (old_[i].sa_handler == SIG_IGN) continue;
      now.sa_handler = forward_stop_signal;
      sigemptyset(&now.sa_mask);
      now.sa_flags = 0;  // no SA_RESTART: waitpid() returns EINTR and the loop sees the signal
      ::sigaction(kStopSignals[i], &now, nullptr);
    }
  }
  ~StopSignals() { restore(); }
  void restore() {
    if (restored_) return;
    restored_ = true;
    for (size_t i = 0; i < std::size(kStopSignals); ++i) ::sigaction(kStopSignals[i], &old_[i], nullptr);
    g_child_slots = 0;
    g_children = nullptr;
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  // Registers a child before the stop signal is checked again, so that one of the two stops it.
  void add(pid_t pid) {
    for (size_t i = 0; i < n_; ++i)
      if (slots_[i] == 0) {
        slots_[i] = pid;
        return;
      }
  }
  void remove(pid_t pid) {
    for (size_t i = 0; i < n_; ++i)
      if (slots_[i] == pid) slots_[i] = 0;
  }

 private:
  std::unique_ptr<volatile std::sig_atomic_t[]> slots_;  // 0 or the pid of a running child
  size_t n_;
  struct sigaction old_[std::size(kStopSignals)]{};
  bool restored_ = false;
};

// One `mdqn train` of a group of runs (one population), its output appended to the first run's
// stdout.log. The child gets the default action of the stop signals and an empty signal mask,
// whatever this process has.
pid_t spawn_train(const std::string& binary, const std::vector<const PlanRun*>& group) {
  std::vector<std::string> args = {binary, "train"};
  for (const PlanRun* run : group) {
    fs::create_directories(run->dir);
    clear_failed_marker(run->dir);  // from an earlier attempt
    const std::string config = (fs::path(run->dir) / "config.yaml").string();
    core::write_file_atomic(config, run->config_yaml);
    args.push_back(config);
  }
  for (const PlanRun* run : group) args.push_back("--run-dir"), args.push_back(run->dir);
  args.push_back("--quiet");
  args.push_back("--stop-with-parent");
  args.push_back(std::to_string(::getpid()));
  const std::string log = (fs::path(group.front()->dir) / "stdout.log").string();
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  sigset_t defaults, empty;
  sigemptyset(&defaults);
  for (int sig : kStopSignals) sigaddset(&defaults, sig);
  sigemptyset(&empty);
  posix_spawnattr_setsigdefault(&attr, &defaults);
  posix_spawnattr_setsigmask(&attr, &empty);
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, binary.c_str(), &actions, &attr, argv.data(), environ);
  posix_spawnattr_destroy(&attr);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::runtime_error("cannot start " + binary + " for run " + group.front()->name);
  return pid;
}
}  // namespace

SweepResult run_sweep(const SweepPlan& plan, int jobs, const std::string& mdqn_binary, int64_t max_population) {
  if (jobs < 1) throw std::invalid_argument("--jobs: expected an integer >= 1, got " + std::to_string(jobs));
  fs::create_directories(fs::path(plan.sweep_dir) / "runs");
  core::write_file_atomic((fs::path(plan.sweep_dir) / "sweep.yaml").string(), plan.sweep_yaml);
  std::vector<std::string> expected = plan.expected_runs;
  if (expected.empty())
    for (const PlanRun& r : plan.runs) expected.push_back(r.name);
  write_expected_runs(plan.sweep_dir, expected);
  SweepResult result;
  result.total = static_cast<int>(plan.runs.size());
  std::vector<size_t> todo;
  for (size_t i = 0; i < plan.runs.size(); ++i) {
    const PlanRun& r = plan.runs[i];
    if (fs::exists(fs::path(r.dir) / "summary.json")) {
      ++result.skipped;
      core::remove_checkpoints(r.dir);  // a kill right after summary.json can leave one behind
      clear_failed_marker(r.dir);       // completed since (trained again by hand, or by another executor)
    } else {
      todo.push_back(i);
    }
  }
  const std::vector<std::vector<size_t>> groups = group_populations(plan, todo, max_population);
  const std::string part = plan.runs.size() < expected.size()
                               ? " of the sweep's " + std::to_string(expected.size()) + " (--only)"
                               : "";
  core::log::info("sweep", plan.sweep + ": " + std::to_string(result.total) + " runs" + part + ", " +
                               std::to_string(result.skipped) + " already complete, " + std::to_string(todo.size()) +
                               " to run in " + std::to_string(groups.size()) + " process(es), " + std::to_string(jobs) +
                               " at a time");
  core::Progress progress("sweep " + plan.sweep, std::max<int64_t>(1, static_cast<int64_t>(todo.size())), "runs");
  std::map<pid_t, std::vector<const PlanRun*>> active;
  size_t next = 0;
  int done = 0;
  StopSignals stop(static_cast<size_t>(jobs));
  bool stopping = false;
  while ((!stopping && next < groups.size()) || !active.empty()) {
    if (g_stop_signal && !stopping) {
      stopping = true;
      core::log::warn("sweep", std::string(strsignal(g_stop_signal)) + ": waiting for " +
                                   std::to_string(active.size()) +
                                   " run process(es) to stop; a rerun resumes them from their checkpoints");
      for (const auto& [pid, group] : active) ::kill(pid, g_stop_signal);
    }
    while (!stopping && next < groups.size() && static_cast<int>(active.size()) < jobs) {
      std::vector<const PlanRun*> group;
      for (size_t i : groups[next]) group.push_back(&plan.runs[i]);
      const pid_t child = spawn_train(mdqn_binary, group);
      active[child] = group;
      stop.add(child);
      ++next;
      if (g_stop_signal) break;  // the top of the loop passes it on to this child too
    }
    if (g_stop_signal && !stopping) continue;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0 && errno == EINTR) continue;
    if (pid < 0) throw std::runtime_error("waitpid failed while running the sweep");
    auto it = active.find(pid);
    if (it == active.end()) continue;
    stop.remove(pid);
    const std::vector<const PlanRun*> group = it->second;
    active.erase(it);
    // A run stopped by the sweep's own stop signal was interrupted, not failed: no failed.txt.
    if (stopping) continue;
    // Runs are judged one by one (summary.json is written atomically when a run completes): a
    // population can finish some runs while one stopped alone.
    const std::string why = describe_wait_status(status);
    const std::string stdout_log = (fs::path(group.front()->dir) / "stdout.log").string();
    for (const PlanRun* run : group) {
      ++done;
      if (fs::exists(fs::path(run->dir) / "summary.json")) {
        ++result.succeeded;
      } else {
        ++result.failed;
        result.failed_runs.push_back(run->name);
        write_failed_marker(run->dir, why, stdout_log);
        core::log::error("sweep", run->name + " failed (" + why + "); see " +
                                      (fs::path(run->dir) / "train.log").string() + " and " + stdout_log);
      }
    }
    progress.update(done, std::to_string(result.failed) + " failed");
  }
  stop.restore();  // the previous signal handlers are back
  if (const int sig = g_stop_signal) {
    // Every child is gone: end as the signal would have ended the sweep at once (its caller sees the
    // signal in the exit status).
    ::signal(sig, SIG_DFL);
    ::raise(sig);
    throw std::runtime_error(std::string("sweep stopped by ") + strsignal(sig));
  }
  progress.finish(std::to_string(result.succeeded) + " ok, " + std::to_string(result.failed) + " failed, " +
                  std::to_string(result.skipped) + " skipped");
  return result;
}

}  // namespace mdqn::experiments
