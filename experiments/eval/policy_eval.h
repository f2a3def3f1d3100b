#pragma once
// `mdqn eval`: an exported TorchScript policy (mdqn export) run greedily with its sequence window
// on a registered env, with return statistics and an optional MP4 of the episodes.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "experiments/rollout/rollout.h"

namespace mdqn::experiments {

/// The fields of an exported policy's metadata that evaluation needs.
struct PolicyMetadata {
  std::string env_id;
  std::map<std::string, std::string> env_options;
  std::vector<int64_t> obs_shape;
  int64_t sequence_length = 0;  ///< T of the window
  int64_t num_actions = 0;
  std::string encoder;
};

/// Reads and validates the metadata of `policy_path` (std::runtime_error naming the file and key).
PolicyMetadata load_policy_metadata(const std::string& policy_path);

struct PolicyEvalOptions {
  std::string policy_path;
  std::string env_id;              ///< "" = the policy's env
  bool env_options_given = false;  ///< true: use env_options instead of the policy's
  std::map<std::string, std::string> env_options;
  int64_t episodes = 10;           ///< >= 1
  uint64_t seed = 0;               ///< episode k resets with seed + k
  std::string video_path;          ///< "" = no video; else an MP4 of every episode, one after another
  double fps = 15.0;               ///< video frame rate (> 0)
};

struct PolicyEvalResult {
  PolicyMetadata metadata;
  std::string env_id;
  std::vector<EpisodeRecord> episodes;
  SeriesStats returns, lengths;
  int64_t video_frames = 0;        ///< one per reset plus one per step
  int video_width = 0, video_height = 0;
  double seconds = 0.0;
};

/// Runs the episodes with the greedy action argmax Q(window). The env's observation shape and
/// action count must match the policy's (std::invalid_argument naming both). A video for an env
/// without an RGB render throws std::invalid_argument listing the envs that have one.
PolicyEvalResult run_policy_eval(const PolicyEvalOptions& options);

/// The summary printed by `mdqn eval`.
std::string format_policy_eval(const PolicyEvalOptions& options, const PolicyEvalResult& result);

}  // namespace mdqn::experiments
