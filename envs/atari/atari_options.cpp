// Id defaults and option parsing of the Atari envs (ale-py 0.12.1 registration.py for the ids).
#include <string>

#include "envs/atari/atari_env.h"
#include "envs/option_layer.h"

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
  config::ConfigReader r({options_layer(id, rest)});
  r.read("frameskip", o.frameskip, config::int_range(1, 1000));
  r.read("repeat_action_probability", o.ale.repeat_action_probability, config::in_range(0.0, 1.0));
  r.read("max_num_frames_per_episode", o.ale.max_num_frames_per_episode, config::int_range(0, int64_t{1} << 31));
  r.read("full_action_space", o.ale.full_action_space);
  r.read("grayscale_obs", o.preprocess.grayscale);
  r.read("screen_size", o.preprocess.screen_size, config::int_range(0, 1024));
  r.read("max_pool_frames", o.max_pool_frames);
  r.read("noop_max", o.noop_max, config::int_range(0, 100000));
  r.read("fire_reset", o.fire_reset);
  r.read("clip_reward", o.clip_reward);
  r.read("terminal_on_life_loss", o.terminal_on_life_loss);
  finish_options(id, rest, r);
  return o;
}

}  // namespace mdqn::envs
