#include "experiments/sweep/stop_with_parent.h"

#include <csignal>
#include <unistd.h>

#ifdef __linux__
#include <sys/prctl.h>
#endif

namespace mdqn::experiments {

void stop_when_parent_exits(pid_t parent_pid) {
#ifdef __linux__
  ::prctl(PR_SET_PDEATHSIG, SIGTERM);
  // The parent may have exited between the spawn and the prctl: then no signal would ever come.
  if (::getppid() != parent_pid) ::raise(SIGTERM);
#else
  (void)parent_pid;
#endif
}

}  // namespace mdqn::experiments
