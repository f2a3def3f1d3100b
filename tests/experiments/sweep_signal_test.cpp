// A `mdqn sweep` stopped with SIGTERM (a `kill` of its pid alone) stops its `mdqn train` children
// before it ends, so no run trains on beside a rerun's process of the same run
// (experiments/sweep/sweep_runner.cpp).
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <thread>

#include "experiments/sweep/run_filter.h"
#include "experiments/sweep/sweep_runner.h"
#include "tests/support/temp_dir.h"

namespace fs = std::filesystem;
using namespace mdqn::experiments;

namespace {
// Polls `done` every 20 ms for up to `seconds`; true once it holds.
template <typename F>
bool within(double seconds, F done) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

pid_t read_pid(const fs::path& p) {
  std::ifstream in(p);
  pid_t pid = 0;
  in >> pid;
  return pid;
}

bool alive(pid_t pid) { return ::kill(pid, 0) == 0 || errno != ESRCH; }
}  // namespace

TEST_CASE("sweep runner: SIGTERM of the sweep stops and waits for its run processes", "[experiments][sweep][signal]") {
  mdqn::testing::TempDir tmp;
  SweepSpec spec = load_sweep(std::string(MDQN_SOURCE_DIR) + "/experiments/configs/quick.yaml");
  spec.out_dir = (tmp.path() / "out").string();
  const SweepPlan plan = select_runs(make_plan(spec, plan_sweep(spec), 1), {"model=dqn", "seed=0,1"}, 1);
  REQUIRE(plan.runs.size() == 2);
  // A stand-in for `mdqn train CONFIG --run-dir DIR --quiet` that writes its pid and trains "forever".
  const std::string fake = tmp.write("train.sh", "#!/bin/sh\necho $$ > \"$4/child.pid\"\nexec sleep 60\n");
  fs::permissions(fake, fs::perms::owner_all);

  const pid_t sweep = fork();
  REQUIRE(sweep >= 0);
  if (sweep == 0) {
    try {
      run_sweep(plan, 2, fake, 1);
    } catch (...) {
    }
    _exit(0);
  }
  std::vector<pid_t> children;
  const bool started = within(20, [&] {
    children.clear();
    for (const PlanRun& r : plan.runs)
      if (const pid_t p = read_pid(fs::path(r.dir) / "child.pid"); p > 0) children.push_back(p);
    return children.size() == 2;
  });
  CHECK(started);
  ::kill(sweep, SIGTERM);
  int status = 0;
  const bool ended = within(20, [&] { return ::waitpid(sweep, &status, WNOHANG) == sweep; });
  if (!ended) ::kill(sweep, SIGKILL), ::waitpid(sweep, &status, 0);
  CHECK(ended);
  // The sweep ends by the signal it got, and only once no child of it is left running.
  CHECK(WIFSIGNALED(status));
  if (WIFSIGNALED(status)) CHECK(WTERMSIG(status) == SIGTERM);
  for (const pid_t child : children) {
    const bool child_alive = alive(child);
    CHECK_FALSE(child_alive);
    if (child_alive) ::kill(child, SIGKILL);  // left running by the sweep: not by this test
  }
  // They were interrupted, not failed: a rerun resumes them, and no failed.txt says otherwise.
  for (const PlanRun& r : plan.runs) CHECK_FALSE(fs::exists(fs::path(r.dir) / "failed.txt"));
}
