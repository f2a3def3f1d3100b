#pragma once
// A CUDA graph of a piece of work over tensors that stay where they are (static inputs, parameters,
// outputs), replayed with one launch. At RL sizes an update or an acting forward is hundreds of small
// kernels whose launches and host-side dispatch cost far more than the kernels themselves.
#include <functional>
#include <memory>

namespace mdqn::core {

class CapturedGraph {
 public:
  /// Whether this build can capture CUDA graphs (its LibTorch has CUDA).
  static bool built();
  CapturedGraph();
  ~CapturedGraph();
  CapturedGraph(const CapturedGraph&) = delete;
  CapturedGraph& operator=(const CapturedGraph&) = delete;

  /// On a side stream of the current device (ordered after the work already queued and before the
  /// work that follows): runs `warmup` twice eagerly (lazy initialisation of cuBLAS / cuDNN handles
  /// and workspaces must not happen inside a capture), then captures `body`. Replaces any earlier
  /// graph (its memory pool is freed first). Throws std::logic_error in a build without CUDA.
  void capture(const std::function<void()>& warmup, const std::function<void()>& body);
  /// Replays the captured body on the current stream.
  void replay();
  bool captured() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mdqn::core
