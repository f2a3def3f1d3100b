#pragma once
// The Python reference update (scripts/bench/python_reference_update.py) as a child process kept
// alive for a whole benchmark, so its timed rounds can alternate with mdqn's in one invocation:
// a slow spell of the machine then hits both sides of the ratio alike.
#include <sys/types.h>

#include <cstdio>
#include <string>

namespace mdqn::experiments {

class PythonReference {
 public:
  /// Starts the reference for `model` in --serve mode and waits for its warm-up to finish. On
  /// failure ok() is false and error() says why (with the child's output).
  explicit PythonReference(const std::string& model);
  ~PythonReference();
  PythonReference(const PythonReference&) = delete;
  PythonReference& operator=(const PythonReference&) = delete;

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }
  /// Runs `updates` updates in the child and returns its updates/s; negative (and error() set) on failure.
  double round(int updates);

 private:
  std::string read_line();
  void fail(const std::string& why);

  pid_t pid_ = -1;
  FILE* to_child_ = nullptr;
  FILE* from_child_ = nullptr;
  std::string error_;
};

}  // namespace mdqn::experiments
