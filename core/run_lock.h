#pragma once
// One process at a time in a run directory (docs/reliability.md, "Kill-and-resume"). Two trainers
// of the same run both remove, truncate and append to its metrics.csv by path and overwrite each
// other's checkpoints; a `mdqn train` left running by a killed sweep and the rerun's new one did
// exactly that. The lock makes the second process stop before it touches anything.
#include <string>

namespace mdqn::core {

/// An exclusive flock(2) on <dir>/run.lock, held while the object lives. The kernel drops it when
/// the process ends, however it ends (SIGKILL included), so a kill never leaves a stale lock. The
/// file is left in place: removing it would let a waiting process and a new one lock two different
/// files of the same name. It holds the pid of the process that last took it, for the error below.
class RunDirLock {
 public:
  static constexpr const char* kFileName = "run.lock";
  /// Takes the lock or throws std::runtime_error naming `dir` (and the holder's pid where known)
  /// when another process, or another RunDirLock of this one, holds it. `dir` must exist.
  explicit RunDirLock(const std::string& dir);
  ~RunDirLock();
  RunDirLock(const RunDirLock&) = delete;
  RunDirLock& operator=(const RunDirLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace mdqn::core
