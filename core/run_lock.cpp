#include "core/run_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace mdqn::core {

namespace {
// The holder's pid as it wrote it ("" while it is between taking the lock and writing its pid).
std::string read_holder(int fd) {
  char buf[32] = {};
  const ssize_t n = ::pread(fd, buf, sizeof(buf) - 1, 0);
  std::string s(buf, n > 0 ? static_cast<size_t>(n) : 0);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s.find_first_not_of("0123456789") == std::string::npos ? s : "";
}
}  // namespace

RunDirLock::RunDirLock(const std::string& dir) {
  const std::string path = (std::filesystem::path(dir) / kFileName).string();
  // O_CLOEXEC: a process this one starts must not inherit the lock and keep it past this one's end.
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw std::runtime_error(dir + ": cannot open " + path + " to lock the run directory: " + std::strerror(errno));
  int rc = 0;
  while ((rc = ::flock(fd_, LOCK_EX | LOCK_NB)) != 0 && errno == EINTR) {
  }
  if (rc != 0) {
    const int err = errno;
    const std::string holder = err == EWOULDBLOCK ? read_holder(fd_) : "";
    ::close(fd_);
    fd_ = -1;
    if (err != EWOULDBLOCK) throw std::runtime_error(dir + ": cannot lock " + path + ": " + std::strerror(err));
    if (holder == std::to_string(::getpid()))
      throw std::runtime_error(dir + ": run directory is already in use by this process (" + path +
                               " is locked; the same run directory given twice?)");
    throw std::runtime_error(dir + ": run directory is in use by another process (" +
                             (holder.empty() ? std::string("its pid is not written yet") : "pid " + holder) +
                             " holds " + path +
                             "); a second writer would corrupt its metrics.csv and checkpoint. "
                             "Wait for that process to end, or stop it, then run this again");
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    // The lock is held all the same; only the pid in the message of a refused process is missing.
  }
}

RunDirLock::~RunDirLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace mdqn::core
