// Id defaults and option parsing of the Atari envs (ale-py 0.12.1 registration.py for the ids).
#include <string>

#include "envs/atari/atari_env.h"
#include "envs/option_layer.h"

namespace mdqn::envs {

void AtariOptions::visit(fields::FieldVisitor& v) {
  using namespace fields;
  v.field("frameskip", frameskip, int_range(1, 1000), "emulated frames per agent step, rewards summed");
  v.field("repeat_action_probability", ale.repeat_action_probability, in_range(0.0, 1.0),
          "sticky actions, decided by ALE per emulated frame");
  v.field("max_num_frames_per_episode", ale.max_num_frames_per_episode, int_range(0, int64_t{1} << 31),
          "frame cap (truncation); 0 = none");
  v.field("full_action_space", ale.full_action_space, "the 18 legal actions instead of the game's minimal set");
  v.field("grayscale_obs", preprocess.grayscale, "one luminance channel instead of RGB");
  v.field("screen_size", preprocess.screen_size, int_range(0, 1024), "square output side in pixels; 0 keeps 210x160");
  v.field("max_pool_frames", max_pool_frames, "Nature DQN: max over the last two frames of each step");
  v.field("noop_max", noop_max, int_range(0, 100000), "> 0: 1..noop_max NOOP frames after reset");
  v.field("fire_reset", fire_reset, "SB3 FireResetEnv: FIRE, then action 2, after reset");
  v.field("clip_reward", clip_reward, "reward -> sign(reward)");
  v.field("terminal_on_life_loss", terminal_on_life_loss, "Gymnasium AtariPreprocessing's switch (Pong has no lives)");
}

AtariOptions parse_atari_options(const std::string& id, const EnvOptions& options) {
  AtariOptions o;
  o.id = id;
  if (id == "ALE/Pong-v5") {
    o.frameskip = 4;
    o.ale.repeat_action_probability = 0.25;
  } else if (id == "PongNoFrameskip-v4") {
    o.frameskip = 1;
    o.ale.repeat_action_probability = 0.0;
  } else {
    throw std::invalid_argument("parse_atari_options: unknown Atari id '" + id +
                                "', expected ALE/Pong-v5 or PongNoFrameskip-v4");
  }
  o.ale.game = "pong";
  o.ale.max_num_frames_per_episode = 108000;

  // rom_path is the one text option: read it here, hand the rest to the typed reader.
  EnvOptions rest = options;
  if (auto it = rest.find("rom_path"); it != rest.end()) {
    o.ale.rom_path = it->second;
    rest.erase(it);
  }
  read_options(id, rest, o);
  return o;
}

}  // namespace mdqn::envs
