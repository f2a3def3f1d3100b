// AleBackend over the PyPI ale-py (0.12.x) through an embedded CPython, via pybind11. The only file of
// the project that includes Python headers. The interpreter is started once per process and never
// finalized (numpy cannot be re-initialised); site-packages come from MDQN_PYTHON_SITE_PACKAGES
// (':'-separated) when set, else from the venv found at configure time (MDQN_ALE_PY_SITE_PACKAGES).
#include <pybind11/embed.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cstdlib>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "envs/atari/ale_backend.h"

namespace py = pybind11;

namespace mdqn::envs::atari {

namespace {

// One Python call per agent step: the frame loop, the reward sum and the screen copy all happen
// here, and getScreenRGB writes straight into numpy views of the C++ frame buffers (the one copy).
constexpr const char* kBridgeSource = R"PY(
import ale_py
from ale_py import ALEInterface, LoggerMode, roms


class MdqnAleBridge:
    def __init__(self, game, rom_path, repeat_action_probability, max_frames, full_action_space):
        ALEInterface.setLoggerMode(LoggerMode.Error)
        self.ale = ALEInterface()
        self.rom = rom_path if rom_path else str(roms.get_rom_path(game))
        self.rap = float(repeat_action_probability)
        self.max_frames = int(max_frames)
        self.full = bool(full_action_space)
        self.actions = []

    def bind(self, last, prev):
        self.last = last
        self.prev = prev

    def load(self, seed):
        ale = self.ale
        ale.setInt("random_seed", int(seed))
        ale.setFloat("repeat_action_probability", self.rap)
        ale.setInt("max_num_frames_per_episode", self.max_frames)
        ale.loadROM(self.rom)
        acts = ale.getLegalActionSet() if self.full else ale.getMinimalActionSet()
        self.actions = list(acts)
        h, w = ale.getScreenDims()
        return [int(a.value) for a in acts], int(h), int(w)

    def reset(self):
        self.ale.reset_game()
        self.ale.getScreenRGB(self.last)

    def step(self, index, frames, stop, pool):
        ale = self.ale
        act = ale.act
        a = self.actions[index]
        reward = 0
        done = 0
        for f in range(frames):
            if pool and f == frames - 1:
                ale.getScreenRGB(self.prev)
            reward += act(a)
            done = f + 1
            if stop and ale.game_over():
                break
        ale.getScreenRGB(self.last)
        if pool and done < frames:
            self.prev[...] = self.last
        return (reward, ale.game_over(with_truncation=False), ale.game_truncated(), ale.lives(), done)
)PY";

std::vector<std::string> site_packages_dirs() {
  std::string list;
  if (const char* env = std::getenv("MDQN_PYTHON_SITE_PACKAGES"); env && *env) {
    list = env;
  } else {
#ifdef MDQN_ALE_PY_SITE_PACKAGES
    list = MDQN_ALE_PY_SITE_PACKAGES;
#endif
  }
  std::vector<std::string> dirs;
  std::stringstream ss(list);
  for (std::string d; std::getline(ss, d, ':');)
    if (!d.empty()) dirs.push_back(d);
  return dirs;
}

// Starts CPython once, puts the venv first on sys.path, then releases the GIL so that any thread
// may drive an env (each call takes the GIL; envs in different threads are serialised by it).
void ensure_interpreter() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (Py_IsInitialized()) return;  // hosted inside a Python process already
    py::initialize_interpreter(/*init_signal_handlers=*/false);
    {
      py::list path = py::module_::import("sys").attr("path");
      const auto dirs = site_packages_dirs();
      for (auto it = dirs.rbegin(); it != dirs.rend(); ++it) path.insert(0, py::str(*it));
    }
    PyEval_SaveThread();
  });
}

// site_packages_dirs() as one ':'-separated list, "" when there are none.
std::string site_packages_list() {
  std::string dirs;
  for (const auto& d : site_packages_dirs()) dirs += (dirs.empty() ? "" : ":") + d;
  return dirs;
}

std::string python_error(const char* what, const std::exception& e) {
  const std::string dirs = site_packages_list();
  return std::string("ALE (ale-py backend): ") + what + " failed: " + e.what() +
         "\n  site-packages searched first: " + (dirs.empty() ? "(none)" : dirs) +
         " (set MDQN_PYTHON_SITE_PACKAGES, or run scripts/setup-deps.sh to install ale-py)";
}

class PythonAleBackend final : public AleBackend {
 public:
  static constexpr int kHeight = 210;  // every 2600 game ALE supports (ALE's getScreenDims)
  static constexpr int kWidth = 160;

  explicit PythonAleBackend(const AleSettings& s) {
    ensure_interpreter();
    py::gil_scoped_acquire gil;
    try {
      py::dict scope;
      scope["__builtins__"] = py::module_::import("builtins");
      scope["__name__"] = "mdqn_ale_bridge";
      py::exec(kBridgeSource, scope);
      bridge_ = scope["MdqnAleBridge"](s.game, s.rom_path, s.repeat_action_probability,
                                       s.max_num_frames_per_episode, s.full_action_space);
      rom_path_ = bridge_.attr("rom").cast<std::string>();
      last_.assign(static_cast<size_t>(kHeight) * kWidth * 3, 0);
      prev_.assign(last_.size(), 0);
      // Views without ownership: a do-nothing capsule as base stops pybind11 from copying.
      py::capsule no_free(last_.data(), [](void*) {});
      const std::vector<py::ssize_t> shape = {kHeight, kWidth, 3};
      bridge_.attr("bind")(py::array_t<uint8_t>(shape, last_.data(), no_free),
                           py::array_t<uint8_t>(shape, prev_.data(), no_free));
      step_ = bridge_.attr("step");
      description_ = "ale-py " + py::module_::import("ale_py").attr("__version__").cast<std::string>() +
                     " (embedded CPython " + py::module_::import("platform").attr("python_version")().cast<std::string>() +
                     ")";
    } catch (const std::exception& e) {
      // Drop the references while the GIL is still held: members die only after `gil` is released.
      step_ = py::object();
      bridge_ = py::object();
      throw std::runtime_error(python_error("starting ALE", e));
    }
  }

  ~PythonAleBackend() override {
    py::gil_scoped_acquire gil;
    step_ = py::object();
    bridge_ = py::object();
  }

  std::string description() const override { return description_; }
  std::string rom_path() const override { return rom_path_; }
  int screen_height() const override { return kHeight; }
  int screen_width() const override { return kWidth; }
  std::vector<int> action_set() const override { return actions_; }

  void load(int32_t ale_seed) override {
    py::gil_scoped_acquire gil;
    try {
      py::tuple r = bridge_.attr("load")(ale_seed);
      actions_ = r[0].cast<std::vector<int>>();
      const int h = r[1].cast<int>(), w = r[2].cast<int>();
      // The frame buffers are bound once, at ALE's fixed 2600 screen size.
      if (h != kHeight || w != kWidth)
        throw std::runtime_error("ALE (ale-py backend): screen is " + std::to_string(h) + "x" + std::to_string(w) +
                                 ", expected " + std::to_string(kHeight) + "x" + std::to_string(kWidth));
    } catch (const std::exception& e) {
      throw std::runtime_error(python_error(("loadROM('" + rom_path_ + "')").c_str(), e));
    }
  }

  const uint8_t* screen() const override { return last_.data(); }
  const uint8_t* prev_screen() const override { return prev_.data(); }

  int lives() const override {
    py::gil_scoped_acquire gil;
    try {
      return bridge_.attr("ale").attr("lives")().cast<int>();
    } catch (const std::exception& e) {
      throw std::runtime_error(python_error("lives", e));
    }
  }

  void reset_game() override {
    {
      py::gil_scoped_acquire gil;
      try {
        bridge_.attr("reset")();
      } catch (const std::exception& e) {
        throw std::runtime_error(python_error("reset_game", e));
      }
    }
  }

  AleStepOutcome act(int action_index, int frames, bool stop_on_game_over, bool keep_prev) override {
    AleStepOutcome out;
    {
      py::gil_scoped_acquire gil;
      try {
        py::tuple r = step_(action_index, frames, stop_on_game_over, keep_prev);
        out.reward = r[0].cast<int64_t>();
        out.game_over = r[1].cast<bool>();
        out.truncated = r[2].cast<bool>();
        out.lives = r[3].cast<int>();
        out.frames = r[4].cast<int>();
      } catch (const std::exception& e) {
        throw std::runtime_error(python_error("act", e));
      }
    }
    return out;
  }

 private:
  py::object bridge_;
  py::object step_;
  std::string rom_path_;
  std::string description_;
  std::vector<int> actions_;
  std::vector<uint8_t> last_;  // written by ALE through the numpy views bound above
  std::vector<uint8_t> prev_;
};

}  // namespace

std::string ale_backend_name() {
  const std::string dirs = site_packages_list();
  return "ale-py through an embedded CPython; envs take turns for its lock (site-packages: " +
         (dirs.empty() ? std::string("none") : dirs) + ")";
}

std::unique_ptr<AleBackend> make_ale_backend(const AleSettings& settings) {
  return std::make_unique<PythonAleBackend>(settings);
}

}  // namespace mdqn::envs::atari
