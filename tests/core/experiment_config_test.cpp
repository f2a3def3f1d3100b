#include "core/experiment_config.h"

#include <catch2/catch.hpp>

#include "models/encoders/encoder_kind.h"
#include "tests/support/temp_dir.h"

using mdqn::config::ConfigError;
using mdqn::core::load_experiment;

namespace {
std::string error_of(const std::string& file, const std::vector<std::string>& overrides = {}) {
  try {
    load_experiment(file, overrides);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("Experiment config: an empty mapping gives the documented defaults", "[core][config]") {
  mdqn::testing::TempDir dir;
  const auto f = dir.write("d.yaml", "run: {}\n");
  const auto c = load_experiment(f);
  CHECK(c.env.id == "highway-fast-v0");
  CHECK(c.model.encoder == "mamba");
  CHECK(c.agent.sequence_length == 8);
  CHECK(c.replay.sampler == "prioritized");
}

TEST_CASE("Experiment config: three mistakes are all reported with file:line", "[core][config]") {
  mdqn::testing::TempDir dir;
  const auto f = dir.write("three.yaml", "agent:\n  lr: -0.1\n  batch_sise: 64\nmodel:\n  encoder: s4\n");
  std::string kinds;  // the registered encoder kinds, in the registry's order
  for (const auto& k : mdqn::models::encoder_names()) kinds += (kinds.empty() ? "" : ", ") + k;
  CHECK(error_of(f) ==
        f + ":5: model.encoder: expected one of {" + kinds + "}, got 's4'\n" +
        f + ":2: agent.lr: expected a number in (0, 10), got '-0.1'\n" +
        f + ":3: agent.batch_sise: unknown key (known keys here: adam_eps, amsgrad, batch_size, double_dqn, "
            "eps_decay_steps, eps_end, eps_start, gamma, grad_clip, gradient_steps, huber_delta, "
            "learning_starts, lr, optimizer, sequence_length, target_update, tau, train_freq, weight_decay)");
}

TEST_CASE("Experiment config: unknown sections and cross-field rules", "[core][config]") {
  mdqn::testing::TempDir dir;
  const auto f = dir.write("x.yaml", "agnet: {}\nagent: {eps_start: 0.1, eps_end: 0.5}\n");
  const std::string msg = error_of(f);
  CHECK_THAT(msg, Catch::Contains(f + ":2: agent.eps_end: expected eps_end <= eps_start"));
  CHECK_THAT(msg, Catch::Contains(f + ":1: agnet: unknown key"));
  const auto t = dir.write("t.yaml", "model: {d_model: 100, transformer: {n_heads: 8}}\n");
  CHECK_THAT(error_of(t), Catch::Contains("model.transformer.n_heads: expected a divisor of model.d_model (100), got 8"));
  // The same rule on the default n_heads, with no transformer section: still file:line (the model
  // section's), found by the libFuzzer harness, which wants every error to name the file.
  const auto d = dir.write("d.yaml", "run: {}\nmodel:\n  d_model: 100\n");
  CHECK_THAT(error_of(d), Catch::Contains(d + ":3: model.transformer.n_heads: expected a divisor"));
  // A CUDA-graph update needs the CUDA device.
  const auto g = dir.write("g.yaml", "run:\n  device: cpu\n  cuda_graph: true\n");
  CHECK_THAT(error_of(g), Catch::Contains(g + ":3: run.cuda_graph: true needs device: cuda (device is 'cpu')"));
}

TEST_CASE("Experiment config: env ids and options are checked by the env", "[core][config]") {
  mdqn::testing::TempDir dir;
  const auto f = dir.write("e.yaml", "env:\n  id: NoSuchEnv-v0\n");
  CHECK_THAT(error_of(f), Catch::Contains(f + ":2: env.id: unknown env id 'NoSuchEnv-v0'"));
  const auto o = dir.write("o.yaml", "env:\n  id: highway-fast-v0\n  options:\n    lanes_cont: 3\n");
  CHECK_THAT(error_of(o), Catch::Contains(f.substr(0, f.size() - 6) + "o.yaml:4: env.options.lanes_cont: unknown key"));
}

TEST_CASE("Experiment config: --set overrides win and are validated", "[core][config]") {
  mdqn::testing::TempDir dir;
  const auto f = dir.write("s.yaml", "agent: {lr: 0.001}\n");
  const auto c = load_experiment(f, {"agent.lr=0.01", "model.encoder=lstm"});
  CHECK(c.agent.lr == 0.01);
  CHECK(c.model.encoder == "lstm");
  CHECK(error_of(f, {"agent.gamma=2"}) == "--set agent.gamma=2: agent.gamma: expected a number in [0, 1], got '2'");
}

TEST_CASE("Experiment config: the resolved YAML loads back to the same config", "[core][config]") {
  mdqn::testing::TempDir dir;
  const auto f = dir.write("r.yaml", "agent: {lr: 0.00063, gamma: 0.99}\nmodel: {encoder: transformer}\n"
                                     "env: {id: highway-fast-v0, options: {vehicles_count: 10}}\n");
  const auto a = load_experiment(f);
  const auto resolved = dir.write("resolved.yaml", mdqn::core::to_yaml(a));
  const auto b = load_experiment(resolved);
  CHECK(mdqn::core::to_yaml(b) == mdqn::core::to_yaml(a));
  CHECK(b.agent.lr == a.agent.lr);
  CHECK(b.env.options.at("vehicles_count") == "10");
}

TEST_CASE("Experiment config: replay.device_storage", "[core][config]") {
  mdqn::testing::TempDir dir;
  const auto on = dir.write("on.yaml", "replay:\n  device_storage: true\n");
  const auto c = load_experiment(on);
  CHECK(c.replay.device_storage);
  CHECK_FALSE(load_experiment(dir.write("none.yaml", "run: {}\n")).replay.device_storage);
  CHECK(load_experiment(dir.write("back.yaml", mdqn::core::to_yaml(c))).replay.device_storage);
  const auto word = dir.write("word.yaml", "run: {}\nreplay:\n  capacity: 500\n  device_storage: yes\n");
  CHECK(error_of(word) == word + ":4: replay.device_storage: expected true or false, got 'yes'");
  const auto list = dir.write("list.yaml", "replay:\n  device_storage: [true]\n");
  CHECK(error_of(list) == list + ":2: replay.device_storage: expected true or false, got a list");
}

TEST_CASE("Experiment config: run.tensorboard", "[core][config]") {
  mdqn::testing::TempDir dir;
  CHECK(load_experiment(dir.write("none.yaml", "run: {}\n")).run.tensorboard);  // on by default
  const auto off = load_experiment(dir.write("off.yaml", "run:\n  tensorboard: false\n"));
  CHECK_FALSE(off.run.tensorboard);
  CHECK_FALSE(load_experiment(dir.write("back.yaml", mdqn::core::to_yaml(off))).run.tensorboard);
  CHECK_FALSE(load_experiment(dir.write("set.yaml", "run: {}\n"), {"run.tensorboard=false"}).run.tensorboard);
  const auto word = dir.write("word.yaml", "run:\n  name: a\n  tensorboard: 1\n");
  CHECK(error_of(word) == word + ":3: run.tensorboard: expected true or false, got '1'");
}

TEST_CASE("Experiment config: each section's own rules come from its field list", "[core][config]") {
  mdqn::testing::TempDir dir;
  const auto f = dir.write("r.yaml",
                           "run:\n  name: a/b\n  baseline_policy: constant:x\n  variant: no_pr\n"
                           "replay:\n  capacity: 4\n  n_step: 5\nagent:\n  batch_size: 4\n  eps_start: 0.2\n"
                           "  eps_end: 0.5\n");
  const std::string msg = error_of(f);
  CHECK_THAT(msg, Catch::Contains(f + ":2: run.name: expected a non-empty name without '/', got 'a/b'"));
  CHECK_THAT(msg, Catch::Contains(f + ":3: run.baseline_policy: expected '' (train), 'random' or 'constant:K'"));
  CHECK_THAT(msg, Catch::Contains(f + ":4: run.variant: expected one of {full, no_per, no_encoder, last_state}"));
  // n_step <= capacity, which the buffer's constructor checks too, is now refused when the file loads.
  CHECK_THAT(msg, Catch::Contains(f + ":7: replay.n_step: expected n_step <= capacity (4), got 5"));
  CHECK_THAT(msg, Catch::Contains(f + ":11: agent.eps_end: expected eps_end <= eps_start (0.2), got 0.5"));
}
