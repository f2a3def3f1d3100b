// AleBackend over ALE's own C++ library (find_package(ale) -> ale::ale-lib, ALE >= 0.8: the
// game_over(with_truncation) / game_truncated() API; scripts/build-ale.sh builds it from ale-py's
// source release). Built instead of the ale-py backend when cmake/Ale.cmake finds it. No Python is
// involved, so envs on different threads emulate in parallel (the ale-py backend takes turns for
// the interpreter's lock). ROMs are not part of the C++ library: `rom_path`, else
// $MDQN_ALE_ROM_DIR/<game>.bin, else the folder compiled in (MDQN_ALE_ROM_DIR: the venv's ale-py ROMs).
#include <ale/ale_interface.hpp>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "envs/atari/ale_backend.h"

#ifndef MDQN_ALE_ROM_DIR
#define MDQN_ALE_ROM_DIR ""
#endif

namespace mdqn::envs::atari {

namespace {

// Where ROMs are looked up when an env names no rom_path: $MDQN_ALE_ROM_DIR, else the folder the
// build compiled in ("" when it has none).
struct RomFolder {
  std::string dir;
  bool from_env = false;
};
RomFolder rom_folder() {
  if (const char* env_dir = std::getenv("MDQN_ALE_ROM_DIR"); env_dir && *env_dir) return {env_dir, true};
  return {MDQN_ALE_ROM_DIR, false};
}

class NativeAleBackend final : public AleBackend {
 public:
  explicit NativeAleBackend(const AleSettings& s) : settings_(s) {
    if (settings_.rom_path.empty()) {
      // ale-py's layout: <dir>/<game>.bin, e.g. MDQN_ALE_ROM_DIR=.venv/lib/python3.11/site-packages/ale_py/roms
      const RomFolder roms = rom_folder();
      if (roms.dir.empty())
        throw std::runtime_error("ALE (native backend): no ROM for '" + settings_.game +
                                 "': set env option rom_path, or MDQN_ALE_ROM_DIR to a folder holding " +
                                 settings_.game + ".bin (ALE's C++ library ships no ROMs)");
      settings_.rom_path = roms.dir + "/" + settings_.game + ".bin";
      if (!std::filesystem::exists(settings_.rom_path))
        throw std::runtime_error("ALE (native backend): no ROM " + settings_.rom_path + " (" +
                                 (roms.from_env ? "from MDQN_ALE_ROM_DIR" : "the build's ROM folder") +
                                 "); set MDQN_ALE_ROM_DIR to a folder holding " + settings_.game +
                                 ".bin, or the env option rom_path");
    }
    ale::Logger::setMode(ale::Logger::Error);
  }

  std::string description() const override { return std::string("native ALE ") + ALE_VERSION; }
  std::string rom_path() const override { return settings_.rom_path; }
  int screen_height() const override { return kHeight; }
  int screen_width() const override { return kWidth; }
  std::vector<int> action_set() const override { return actions_; }

  void load(int32_t ale_seed) override {
    // A fresh interface per load, as the settings are read only inside loadROM.
    ale_ = std::make_unique<ale::ALEInterface>();
    ale_->setInt("random_seed", ale_seed);
    ale_->setFloat("repeat_action_probability", static_cast<float>(settings_.repeat_action_probability));
    ale_->setInt("max_num_frames_per_episode", static_cast<int>(settings_.max_num_frames_per_episode));
    ale_->loadROM(settings_.rom_path);
    const ale::ActionVect set = settings_.full_action_space ? ale_->getLegalActionSet() : ale_->getMinimalActionSet();
    action_values_ = set;
    actions_.clear();
    for (ale::Action a : set) actions_.push_back(static_cast<int>(a));
    const auto& screen = ale_->getScreen();
    if (static_cast<int>(screen.height()) != kHeight || static_cast<int>(screen.width()) != kWidth)
      throw std::runtime_error("ALE (native backend): screen is " + std::to_string(screen.height()) + "x" +
                               std::to_string(screen.width()) + ", expected 210x160");
  }

  void reset_game() override {
    require_loaded();
    ale_->reset_game();
    ale_->getScreenRGB(last_);
  }

  AleStepOutcome act(int action_index, int frames, bool stop_on_game_over, bool keep_prev) override {
    require_loaded();
    const ale::Action a = action_values_.at(static_cast<size_t>(action_index));
    AleStepOutcome out;
    for (int f = 0; f < frames; ++f) {
      if (keep_prev && f == frames - 1) ale_->getScreenRGB(prev_);
      out.reward += ale_->act(a);
      out.frames = f + 1;
      if (stop_on_game_over && ale_->game_over()) break;
    }
    ale_->getScreenRGB(last_);
    if (keep_prev && out.frames < frames) prev_ = last_;
    out.game_over = ale_->game_over(/*with_truncation=*/false);
    out.truncated = ale_->game_truncated();
    out.lives = ale_->lives();
    return out;
  }

  int lives() const override {
    require_loaded();
    return ale_->lives();
  }
  const uint8_t* screen() const override { return last_.data(); }
  const uint8_t* prev_screen() const override { return prev_.data(); }

 private:
  static constexpr int kHeight = 210;
  static constexpr int kWidth = 160;

  void require_loaded() const {
    if (!ale_) throw std::logic_error("ALE (native backend): load() must come first");
  }

  AleSettings settings_;
  std::unique_ptr<ale::ALEInterface> ale_;
  ale::ActionVect action_values_;
  std::vector<int> actions_;
  // getScreenRGB resizes these to 210 * 160 * 3 and writes the palette colours straight in.
  std::vector<unsigned char> last_ = std::vector<unsigned char>(kHeight * kWidth * 3, 0);
  std::vector<unsigned char> prev_ = std::vector<unsigned char>(kHeight * kWidth * 3, 0);
};

}  // namespace

std::string ale_backend_name() {
  const RomFolder roms = rom_folder();
  const std::string where = roms.from_env      ? roms.dir + " from MDQN_ALE_ROM_DIR"
                            : !roms.dir.empty() ? roms.dir
                                                : std::string("none: set MDQN_ALE_ROM_DIR or rom_path");
  return std::string("ALE ") + ALE_VERSION + " C++ library, no Python (ROMs: " + where + ")";
}

std::unique_ptr<AleBackend> make_ale_backend(const AleSettings& settings) {
  return std::make_unique<NativeAleBackend>(settings);
}

}  // namespace mdqn::envs::atari
