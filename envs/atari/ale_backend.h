#pragma once
// The emulator behind the Atari envs: one ALE instance, driven one AGENT step per call (the frame
// loop runs inside the backend, so the embedded-Python bridge costs one call per step, not per frame).
// Two implementations, chosen at configure time (cmake/Ale.cmake): ale_python_backend.cpp (ale-py
// 0.12 through an embedded CPython) and ale_native_backend.cpp (ALE's C++ library, ale::ale-lib).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace mdqn::envs::atari {

/// ALE settings applied before every loadROM (ALE reads them only there). Names are ALE's keys.
struct AleSettings {
  std::string game = "pong";                 ///< ale-py ROM name (roms.get_rom_path(game))
  std::string rom_path;                      ///< "" = the ROM bundled with ale-py; native backend: required
  double repeat_action_probability = 0.25;   ///< sticky actions, decided by ALE per emulated frame
  int64_t max_num_frames_per_episode = 108000;  ///< frame cap (truncation); 0 = none
  bool full_action_space = false;            ///< true: the 18 legal actions; false: the game's minimal set
};

/// What one agent step did. `reward` is summed over the frames actually emulated.
struct AleStepOutcome {
  int64_t reward = 0;
  bool game_over = false;   ///< ALE game_over(with_truncation = false): the game itself ended
  bool truncated = false;   ///< ALE game_truncated(): the frame cap was hit
  int lives = 0;
  int frames = 0;           ///< emulated frames, < requested when stop_on_game_over cut the loop
};

class AleBackend {
 public:
  virtual ~AleBackend() = default;
  /// e.g. "ale-py 0.12.1 (embedded CPython 3.11.2)" or "native ALE".
  virtual std::string description() const = 0;
  /// The ROM file loaded (verified against the expected md5 by the env).
  virtual std::string rom_path() const = 0;
  virtual int screen_height() const = 0;  ///< 210 for every 2600 game ALE supports
  virtual int screen_width() const = 0;   ///< 160
  /// ALE `Action` enum values, in agent-index order (minimal set or legal set). Valid after load().
  virtual std::vector<int> action_set() const = 0;
  /// Sets random_seed = `ale_seed` (and the settings), then loadROM: what Gymnasium's reset(seed) does.
  virtual void load(int32_t ale_seed) = 0;
  /// reset_game(); screen() then holds the first frame.
  virtual void reset_game() = 0;
  /// Emulates `frames` frames of action_set()[action_index], stopping early after a game-over frame
  /// when `stop_on_game_over`. screen() then holds the final frame and, when `keep_prev`,
  /// prev_screen() the frame before it (for max-pooling; the final frame again if the loop stopped
  /// early). Precondition: 0 <= action_index < action_set().size(), frames >= 1.
  virtual AleStepOutcome act(int action_index, int frames, bool stop_on_game_over, bool keep_prev) = 0;
  /// ALE lives() now (0 for games without lives, Pong included).
  virtual int lives() const = 0;
  /// The current screen, height x width x 3 RGB, row-major, owned by the backend (ALE writes it
  /// directly: the only copy of a frame between the emulator and the env).
  virtual const uint8_t* screen() const = 0;
  /// The screen before the last frame of the latest act(keep_prev = true).
  virtual const uint8_t* prev_screen() const = 0;
};

/// What make_ale_backend builds, for `mdqn version`; starts nothing.
std::string ale_backend_name();

/// The backend this build was configured with; throws std::runtime_error with the reason when the
/// emulator cannot start (ale-py missing at run time, unreadable ROM, ...).
std::unique_ptr<AleBackend> make_ale_backend(const AleSettings& settings);

}  // namespace mdqn::envs::atari
