#pragma once
// Atari 2600 games through the real ALE emulator and ROM (ale_backend.h), with Gymnasium's ids and
// semantics: ALE/Pong-v5 (frameskip 4, sticky actions 0.25) and PongNoFrameskip-v4 (1, 0.0), minimal
// action set, 108 000-frame cap -> truncated. Upstream: ale-py 0.12.1 src/ale/python/env.py.
//
// Observation (the agent sees ONE preprocessed frame per step; the DQN trainer builds the T-frame
// sequences): by default 84x84 grayscale, shape {84, 84}, values 0..255 as float32 through the Env
// API. Pixel consumers should use the typed path, which skips the float conversion:
//   reset_frame(seed) / step_frame(action) -> frame(): uint8, row-major, observation_shape() elements.
// The RGB screen (210x160x3) behind the current frame is render_rgb() (for videos).
//
// One agent step (frameskip k; max_pool_frames pools the last two):
//   act a - frame 1 - frame 2 - ... - frame k-1 - frame k --> [max(k-1, k)] - gray - resize -> frame()
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "envs/atari/ale_backend.h"
#include "envs/atari/atari_preprocessing.h"
#include "envs/env.h"
#include "envs/numpy_rng/numpy_rng.h"
#include "fields/field_visitor.h"

namespace mdqn::envs {

/// Everything an Atari env is built from. Keys of EnvOptions carry these names (Gymnasium's
/// AtariEnv / AtariPreprocessing and SB3 wrapper names); defaults depend on the id.
struct AtariOptions {
  std::string id = "ALE/Pong-v5";
  atari::AleSettings ale;            ///< repeat_action_probability, max_num_frames_per_episode, rom_path, ...
  std::string rom_md5 = "60e0ea3cbe0913d39803477945e9e5ec";  ///< Pong (Video Olympics); checked on load
  int frameskip = 4;                 ///< emulated frames per agent step, rewards summed
  atari::PreprocessConfig preprocess;  ///< grayscale_obs (true), screen_size (84; 0 = native size)
  bool max_pool_frames = false;      ///< Nature DQN: max over the last two frames (loop stops on game over)
  int noop_max = 0;                  ///< > 0: 1..noop_max NOOP frames after reset (Gymnasium's draw)
  bool fire_reset = false;           ///< SB3 FireResetEnv: FIRE then action 2 after reset
  bool clip_reward = false;          ///< reward -> sign(reward)
  bool terminal_on_life_loss = false;  ///< Gymnasium AtariPreprocessing's switch (Pong has no lives)

  /// The option list (`env.options`) but `rom_path`, which is taken verbatim: the reader and the
  /// docs table walk it.
  void visit(fields::FieldVisitor& v);
};

/// Defaults for `id` ("ALE/Pong-v5" or "PongNoFrameskip-v4") overridden by `options`. Keys:
/// frameskip, repeat_action_probability, max_num_frames_per_episode, full_action_space, rom_path,
/// grayscale_obs, screen_size, max_pool_frames, noop_max, fire_reset, clip_reward,
/// terminal_on_life_loss. Unknown keys or bad values throw EnvOptionError.
AtariOptions parse_atari_options(const std::string& id, const EnvOptions& options);

/// Result of a typed step; the frame itself is AtariEnv::frame().
struct FrameStep {
  double reward = 0.0;
  bool terminated = false;
  bool truncated = false;
};

class AtariEnv : public Env {
 public:
  /// Starts the emulator and loads (and md5-checks) the ROM. Throws std::runtime_error if the backend
  /// cannot start or the ROM's md5 differs (the message names the file, the expected and actual md5).
  explicit AtariEnv(AtariOptions options);
  ~AtariEnv() override;

  std::string id() const override { return options_.id; }
  std::vector<int64_t> observation_shape() const override { return preprocessor_.output_shape(); }
  int64_t num_actions() const override { return static_cast<int64_t>(action_set_.size()); }
  /// Gymnasium's get_action_meanings(): NOOP, FIRE, RIGHT, LEFT, RIGHTFIRE, LEFTFIRE for Pong.
  std::vector<std::string> action_names() const override;
  /// Gymnasium's reset(seed=seed): SeedSequence(seed) -> (np_seed, ale_seed); ALE random_seed =
  /// int32(ale_seed), ROM reloaded, game reset; no-op draws from default_rng(np_seed).
  std::vector<float> reset(uint64_t seed) override;
  StepResult step(int64_t action) override;

  /// Typed uint8 path (no float conversion): same semantics as reset()/step().
  void reset_frame(uint64_t seed);
  FrameStep step_frame(int64_t action);
  /// The current observation, observation_shape() uint8 elements, row-major.
  const std::vector<uint8_t>& frame() const { return frame_; }
  /// The current RGB screen, {screen_height, screen_width, 3} row-major (before preprocessing).
  std::vector<uint8_t> render_rgb() const;
  std::vector<int64_t> screen_shape() const;
  /// render_rgb() as the Env hook (210 x 160 for Pong); needs no OpenCV.
  bool has_rgb_render() const override { return true; }
  RgbImage render_rgb_image() const override;
  /// ALE `Action` enum values behind the agent indices (Pong: 0, 1, 3, 4, 11, 12).
  const std::vector<int>& ale_action_set() const { return action_set_; }
  /// The backend in use, e.g. "ale-py 0.12.1 (embedded CPython 3.11.2)".
  std::string backend_description() const { return backend_->description(); }
  const AtariOptions& options() const { return options_; }

 private:
  void load_and_reset(uint64_t seed);
  FrameStep agent_step(int index);
  void update_frame();
  std::vector<float> frame_as_float() const;

  AtariOptions options_;
  std::unique_ptr<atari::AleBackend> backend_;
  atari::FramePreprocessor preprocessor_;
  std::vector<int> action_set_;
  std::vector<uint8_t> frame_;
  std::unique_ptr<NumpyRng> np_random_;  // Gymnasium's env.unwrapped.np_random (noop draws)
  int lives_ = 0;
  bool pooled_ = false;  // whether prev_screen() belongs to the latest step
};

}  // namespace mdqn::envs
