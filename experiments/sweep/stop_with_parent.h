#pragma once
// A sweep's `mdqn train` child ends when the sweep does, however the sweep ends: a SIGKILL of the
// sweep cannot pass the signal on (sweep_runner.cpp forwards only the catchable ones), and a child
// left training would hold its run directory against the rerun's process.
#include <sys/types.h>

namespace mdqn::experiments {

/// Asks the kernel to send this process SIGTERM when its parent exits (Linux; elsewhere a no-op),
/// and raises it at once if the parent, `parent_pid`, has already exited.
void stop_when_parent_exits(pid_t parent_pid);

}  // namespace mdqn::experiments
