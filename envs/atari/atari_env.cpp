// AtariEnv: Gymnasium's AtariEnv step/reset over an AleBackend, plus the DQN wrappers of
// AtariPreprocessing / SB3 as switches (atari_env.h has the step diagram).
#include "envs/atari/atari_env.h"

#include <stdexcept>

#include "envs/atari/md5.h"

namespace mdqn::envs {

namespace {
// ALE's Action enum (src/ale/common/Constants.h) in value order; Gymnasium's action meanings.
const char* const kActionMeaning[18] = {"NOOP",        "FIRE",         "UP",           "RIGHT",        "LEFT",
                                        "DOWN",        "UPRIGHT",      "UPLEFT",       "DOWNRIGHT",    "DOWNLEFT",
                                        "UPFIRE",      "RIGHTFIRE",    "LEFTFIRE",     "DOWNFIRE",     "UPRIGHTFIRE",
                                        "UPLEFTFIRE",  "DOWNRIGHTFIRE", "DOWNLEFTFIRE"};
constexpr int kAleNoop = 0;
constexpr int kAleFire = 1;

int index_of(const std::vector<int>& set, int ale_action) {
  for (size_t i = 0; i < set.size(); ++i)
    if (set[i] == ale_action) return static_cast<int>(i);
  return -1;
}
}  // namespace

AtariEnv::AtariEnv(AtariOptions options)
    : options_(std::move(options)),
      backend_(atari::make_ale_backend(options_.ale)),
      preprocessor_(options_.preprocess, backend_->screen_height(), backend_->screen_width()) {
  const std::string rom = backend_->rom_path();
  const std::string md5 = atari::md5_file_hex(rom);
  if (md5 != options_.rom_md5)
    throw std::runtime_error(options_.id + ": ROM '" + rom + "' has md5 " + md5 + ", expected " + options_.rom_md5 +
                             " (the ROM ALE and Gymnasium use for this game)");
  // The action set (hence num_actions) is known only once a ROM is loaded: load it now, with the
  // seed a later reset(0) would use.
  load_and_reset(0);
  if (options_.noop_max > 0 && index_of(action_set_, kAleNoop) != 0)
    throw std::runtime_error(options_.id + ": noop_max needs NOOP as action 0");
  if (options_.fire_reset && (index_of(action_set_, kAleFire) != 1 || action_set_.size() < 3))
    throw std::runtime_error(options_.id + ": fire_reset needs FIRE as action 1 and at least 3 actions");
}

AtariEnv::~AtariEnv() = default;

std::vector<std::string> AtariEnv::action_names() const {
  std::vector<std::string> names;
  for (int a : action_set_) names.push_back(a >= 0 && a < 18 ? kActionMeaning[a] : std::to_string(a));
  return names;
}

std::vector<int64_t> AtariEnv::screen_shape() const {
  return {backend_->screen_height(), backend_->screen_width(), 3};
}

std::vector<uint8_t> AtariEnv::render_rgb() const {
  const size_t n = static_cast<size_t>(backend_->screen_height()) * backend_->screen_width() * 3;
  return std::vector<uint8_t>(backend_->screen(), backend_->screen() + n);
}

RgbImage AtariEnv::render_rgb_image() const {
  RgbImage image;
  image.width = backend_->screen_width();
  image.height = backend_->screen_height();
  image.pixels = render_rgb();
  return image;
}

void AtariEnv::load_and_reset(uint64_t seed) {
  // ale-py's seed_game(): two uint32 words of SeedSequence(seed); the second, cast to int32 as
  // np.int32 does, seeds ALE (sticky actions); the first seeds the env's numpy Generator.
  const auto words = SeedSequence(seed).generate_state32(2);
  np_random_ = std::make_unique<NumpyRng>(static_cast<uint64_t>(words[0]));
  backend_->load(static_cast<int32_t>(words[1]));
  action_set_ = backend_->action_set();
  backend_->reset_game();
  pooled_ = false;
}

void AtariEnv::reset_frame(uint64_t seed) {
  load_and_reset(seed);
  // Gymnasium AtariPreprocessing: 1..noop_max single NOOP frames, restarting the game (same seed)
  // if it ends during them.
  if (options_.noop_max > 0) {
    const int64_t noops = np_random_->integers(1, options_.noop_max + 1);
    for (int64_t i = 0; i < noops; ++i) {
      const auto r = backend_->act(0, 1, false, false);
      if (r.game_over || r.truncated) load_and_reset(seed);
    }
    pooled_ = false;
  }
  // SB3 FireResetEnv: FIRE, then action 2, each a full agent step; reset if either ends the game.
  if (options_.fire_reset) {
    for (int a : {1, 2}) {
      const FrameStep s = agent_step(a);
      if (s.terminated || s.truncated) load_and_reset(seed);
    }
  }
  lives_ = backend_->lives();
  update_frame();
}

FrameStep AtariEnv::agent_step(int index) {
  const bool pool = options_.max_pool_frames;
  const atari::AleStepOutcome r = backend_->act(index, options_.frameskip, /*stop_on_game_over=*/pool, pool);
  pooled_ = pool;
  FrameStep s;
  s.reward = static_cast<double>(r.reward);
  s.terminated = r.game_over;
  s.truncated = r.truncated;
  if (options_.terminal_on_life_loss) {
    if (r.lives < lives_) s.terminated = true;
    lives_ = r.lives;
  }
  return s;
}

FrameStep AtariEnv::step_frame(int64_t action) {
  check_action(options_.id, action, num_actions());
  FrameStep s = agent_step(static_cast<int>(action));
  if (options_.clip_reward) s.reward = s.reward > 0 ? 1.0 : (s.reward < 0 ? -1.0 : 0.0);
  update_frame();
  return s;
}

void AtariEnv::update_frame() {
  frame_.resize(static_cast<size_t>(preprocessor_.output_size()));
  if (pooled_)
    preprocessor_.apply_max(backend_->screen(), backend_->prev_screen(), frame_.data());
  else
    preprocessor_.apply(backend_->screen(), frame_.data());
}

std::vector<float> AtariEnv::frame_as_float() const { return std::vector<float>(frame_.begin(), frame_.end()); }

std::vector<float> AtariEnv::reset(uint64_t seed) {
  reset_frame(seed);
  return frame_as_float();
}

StepResult AtariEnv::step(int64_t action) {
  const FrameStep s = step_frame(action);
  StepResult out;
  out.observation = frame_as_float();
  out.reward = s.reward;
  out.terminated = s.terminated;
  out.truncated = s.truncated;
  return out;
}

}  // namespace mdqn::envs
