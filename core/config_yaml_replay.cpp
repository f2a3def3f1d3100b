// YAML <-> replay::ReplayConfig. Keys mirror the struct fields (replay/replay_config.h).
#include "core/experiment_config.h"

namespace mdqn::core {

void decode(ConfigReader& r, replay::ReplayConfig& c) {
  r.read("capacity", c.capacity, int_range(1, int64_t(1) << 40));
  r.read_choice("sampler", c.sampler, {"prioritized", "uniform"});
  r.read_choice("storage", c.storage, {"sequence", "last_state"});
  r.read_choice("padding", c.padding, {"repeat", "zero"});
  r.read("alpha", c.alpha, in_range(0.0, 1.0));
  r.read("beta0", c.beta0, in_range(0.0, 1.0));
  r.read("priority_eps", c.priority_eps, positive());
  r.read("clip_priority_td", c.clip_priority_td);
  r.read_choice("weight_norm", c.weight_norm, {"batch_max", "global_max"});
  r.read("n_step", c.n_step, int_range(1, 1000));
  r.read("bootstrap_truncated", c.bootstrap_truncated);
  r.read_choice("obs_dtype", c.obs_dtype, {"float32", "uint8"});
  r.read("device_storage", c.device_storage);
}

void emit(YAML::Emitter& out, const replay::ReplayConfig& c) {
  out << YAML::BeginMap;
  out << YAML::Key << "capacity" << YAML::Value << c.capacity;
  out << YAML::Key << "sampler" << YAML::Value << c.sampler;
  out << YAML::Key << "storage" << YAML::Value << c.storage;
  out << YAML::Key << "padding" << YAML::Value << c.padding;
  out << YAML::Key << "alpha" << YAML::Value << c.alpha;
  out << YAML::Key << "beta0" << YAML::Value << c.beta0;
  out << YAML::Key << "priority_eps" << YAML::Value << c.priority_eps;
  out << YAML::Key << "clip_priority_td" << YAML::Value << c.clip_priority_td;
  out << YAML::Key << "weight_norm" << YAML::Value << c.weight_norm;
  out << YAML::Key << "n_step" << YAML::Value << c.n_step;
  out << YAML::Key << "bootstrap_truncated" << YAML::Value << c.bootstrap_truncated;
  out << YAML::Key << "obs_dtype" << YAML::Value << c.obs_dtype;
  out << YAML::Key << "device_storage" << YAML::Value << c.device_storage;
  out << YAML::EndMap;
}

}  // namespace mdqn::core
