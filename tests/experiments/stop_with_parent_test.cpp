// A run process that asked to stop with its parent gets SIGTERM when the parent is SIGKILLed, the
// one signal a sweep cannot pass on to its children (experiments/sweep/stop_with_parent.h).
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <csignal>

#include "experiments/sweep/stop_with_parent.h"

TEST_CASE("stop_when_parent_exits: a SIGKILL of the parent ends the child with SIGTERM", "[experiments][sweep][signal]") {
  // Orphans are reparented to this process (not to init), so the test can reap the grandchild and
  // read how it ended.
  REQUIRE(::prctl(PR_SET_CHILD_SUBREAPER, 1) == 0);
  int pipe_fds[2];
  REQUIRE(::pipe(pipe_fds) == 0);
  const pid_t parent = ::fork();
  REQUIRE(parent >= 0);
  if (parent == 0) {
    const pid_t self = ::getpid();
    const pid_t child = ::fork();
    if (child == 0) {
      // As in a real run process: SIGTERM's default action, not the handler Catch installed in
      // this binary (which would report a failure from the forked copy and print its totals).
      std::signal(SIGTERM, SIG_DFL);
      mdqn::experiments::stop_when_parent_exits(self);
      // The child alone writes, once: its pid is also the "ready" signal (one write below
      // PIPE_BUF is atomic, so it cannot interleave with anything).
      const pid_t me = ::getpid();
      if (::write(pipe_fds[1], &me, sizeof(me)) != sizeof(me)) _exit(3);
      ::sleep(60);  // "trains" until the signal
      _exit(0);
    }
    ::pause();
    _exit(0);
  }
  pid_t child = 0;
  REQUIRE(::read(pipe_fds[0], &child, sizeof(child)) == sizeof(child));
  REQUIRE(child > 0);
  ::kill(parent, SIGKILL);
  int status = 0;
  REQUIRE(::waitpid(parent, &status, 0) == parent);
  // A child that never gets the signal ends this test binary by SIGALRM instead of hanging it.
  ::alarm(20);
  REQUIRE(::waitpid(child, &status, 0) == child);
  ::alarm(0);
  CHECK(WIFSIGNALED(status));
  if (WIFSIGNALED(status)) CHECK(WTERMSIG(status) == SIGTERM);
  ::prctl(PR_SET_CHILD_SUBREAPER, 0);
  ::close(pipe_fds[0]);
  ::close(pipe_fds[1]);
}
