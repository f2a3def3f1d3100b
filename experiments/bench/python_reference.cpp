// Child-process plumbing for the Python reference update: two pipes, a line protocol
// ("ready" after warm-up; "N" -> one JSON line with updates_per_s; "quit").
#include "experiments/bench/python_reference.h"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <csignal>
#include <cstdlib>
#include <string>

#include "core/allocator.h"

namespace mdqn::experiments {

PythonReference::PythonReference(const std::string& model) {
  // A child that died must show up as a failed round, not kill mdqn with SIGPIPE on the next write.
  std::signal(SIGPIPE, SIG_IGN);
  const char* py = std::getenv("MDQN_PYTHON");
  const std::string python = py ? py : "/usr/bin/python3";
  const std::string cmd = core::allocator_env() + " exec " + python + " " + MDQN_SOURCE_DIR +
                          "/scripts/bench/python_reference_update.py --model " + model + " --serve 2>&1";
  int in[2], out[2];  // in: parent -> child stdin; out: child stdout -> parent
  if (pipe(in) != 0 || pipe(out) != 0) {
    fail("pipe() failed");
    return;
  }
  pid_ = fork();
  if (pid_ < 0) {
    fail("fork() failed");
    return;
  }
  if (pid_ == 0) {
    dup2(in[0], STDIN_FILENO);
    dup2(out[1], STDOUT_FILENO);
    close(in[0]), close(in[1]), close(out[0]), close(out[1]);
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  close(in[0]), close(out[1]);
  to_child_ = fdopen(in[1], "w");
  from_child_ = fdopen(out[0], "r");
  std::string seen;
  for (std::string line = read_line(); !line.empty(); line = read_line()) {
    if (line.rfind("ready", 0) == 0) return;
    seen += line;
  }
  fail("Python reference did not start (needs Debian's python3-torch; " + python + "): " + seen.substr(0, 300));
}

PythonReference::~PythonReference() {
  if (to_child_) {
    std::fputs("quit\n", to_child_);
    std::fclose(to_child_);
  }
  if (from_child_) std::fclose(from_child_);
  if (pid_ > 0) waitpid(pid_, nullptr, 0);
}

std::string PythonReference::read_line() {
  if (!from_child_) return "";
  std::string line;
  std::array<char, 512> buf{};
  while (std::fgets(buf.data(), buf.size(), from_child_)) {
    line += buf.data();
    if (!line.empty() && line.back() == '\n') break;
  }
  return line;
}

void PythonReference::fail(const std::string& why) {
  if (error_.empty()) error_ = why;
}

double PythonReference::round(int updates) {
  if (!ok()) return -1;
  if (std::fprintf(to_child_, "%d\n", updates) < 0 || std::fflush(to_child_) != 0) {
    fail("Python reference exited before a round");
    return -1;
  }
  const std::string line = read_line();
  const auto k = line.find("\"updates_per_s\": ");
  if (k == std::string::npos) {
    fail("Python reference round failed: " + line.substr(0, 300));
    return -1;
  }
  return std::stod(line.substr(k + 17));
}

}  // namespace mdqn::experiments
