// Id defaults and option parsing of the Atari envs (ale-py 0.12.1 registration.py for the ids).
#include <string>

#include "envs/atari/atari_env.h"
#include "envs/env_options.h"

namespace mdqn::envs {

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
  OptionReader r(id, rest);
  r.read("frameskip", o.frameskip, 1, 1000);
  r.read("repeat_action_probability", o.ale.repeat_action_probability, 0.0, 1.0);
  r.read("max_num_frames_per_episode", o.ale.max_num_frames_per_episode, 0, int64_t{1} << 31);
  r.read("full_action_space", o.ale.full_action_space);
  r.read("grayscale_obs", o.preprocess.grayscale);
  r.read("screen_size", o.preprocess.screen_size, 0, 1024);
  r.read("max_pool_frames", o.max_pool_frames);
  r.read("noop_max", o.noop_max, 0, 100000);
  r.read("fire_reset", o.fire_reset);
  r.read("clip_reward", o.clip_reward);
  r.read("terminal_on_life_loss", o.terminal_on_life_loss);
  r.finish();
  return o;
}

}  // namespace mdqn::envs
