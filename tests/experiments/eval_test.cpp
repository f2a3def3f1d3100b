// `mdqn export` + `mdqn eval` on a tiny trained run: the exported policy acts like the native
// network, the video has one frame per reset and per step, and bad inputs give clear errors.
#include "tests/support/catch_torch.h"

#include <filesystem>

#include "core/experiment_config.h"
#include "core/sequence_window.h"
#include "core/trainer.h"
#include "envs/lunar_lander/lunar_render.h"
#include "envs/registry.h"
#include "experiments/eval/export_run.h"
#include "experiments/eval/policy_eval.h"
#include "experiments/eval/video_writer.h"
#include "tests/support/temp_dir.h"
#include "models/mamba_block.h"

namespace fs = std::filesystem;
using namespace mdqn;

namespace {

core::ExperimentConfig tiny(const std::string& encoder) {
  core::ExperimentConfig c;
  c.run.total_steps = 120;
  c.run.eval_episodes = 1;
  c.run.checkpoint_every = 0;
  c.model.encoder = encoder;
  c.model.d_model = 16;
  c.model.embedding.hidden = {16};
  c.model.options<mdqn::models::MambaConfig>().d_state = 4;
  c.agent.sequence_length = 4;
  c.agent.batch_size = 8;
  c.agent.learning_starts = 60;
  c.replay.capacity = 500;
  return c;
}

// Greedy returns of the native network saved in the run, with the same window and seeds as eval.
std::vector<double> native_returns(const core::ExperimentConfig& cfg, const std::string& run, int64_t episodes,
                                   uint64_t seed) {
  auto env = envs::make(cfg.env.id, cfg.env.options);
  const auto shape = env->observation_shape();
  models::QNetwork net(cfg.model, shape, env->num_actions(), cfg.agent.sequence_length);
  torch::load(net, (fs::path(run) / "model.pt").string());
  net->eval();
  torch::NoGradGuard no_grad;
  int64_t size = 1;
  for (int64_t d : shape) size *= d;
  std::vector<int64_t> in = {1, cfg.agent.sequence_length};
  in.insert(in.end(), shape.begin(), shape.end());
  core::SequenceWindow window(size, cfg.agent.sequence_length);
  std::vector<double> out;
  for (int64_t k = 0; k < episodes; ++k) {
    window.reset(env->reset(seed + k));
    double total = 0;
    for (;;) {
      const auto obs = torch::from_blob(const_cast<float*>(window.data().data()), in, torch::kFloat32);
      const auto s = env->step(net->forward(obs).argmax(1).item<int64_t>());
      total += s.reward;
      if (s.terminated || s.truncated) break;
      window.push(s.observation);
    }
    out.push_back(total);
  }
  return out;
}

}  // namespace

TEST_CASE("mdqn eval: an exported tiny run acts like the native network and writes a video", "[experiments][eval]") {
  torch::manual_seed(0);
  testing::TempDir dir;
  const std::string run = (dir.path() / "run").string(), policy = (dir.path() / "policy.pt").string();
  const core::ExperimentConfig cfg = tiny("mamba");
  core::TrainOptions quiet;
  quiet.show_progress = false;
  core::train(cfg, run, quiet);

  const models::ExportReport report = experiments::export_run(run, policy);
  CHECK(report.max_abs_diff <= 1e-5);
  CHECK(fs::exists(report.check_path));

  experiments::PolicyEvalOptions o;
  o.policy_path = policy;
  o.episodes = 2;
  o.seed = 7;
  const auto r = experiments::run_policy_eval(o);
  CHECK(r.env_id == "highway-fast-v0");
  CHECK(r.metadata.sequence_length == 4);
  REQUIRE(r.episodes.size() == 2);
  const std::vector<double> native = native_returns(cfg, run, 2, 7);
  for (size_t k = 0; k < 2; ++k) {
    CHECK(r.episodes[k].seed == 7 + k);
    CHECK(r.episodes[k].length >= 1);
    CHECK(r.episodes[k].episode_return == Approx(native[k]).epsilon(1e-9));
  }
  CHECK_THAT(experiments::format_policy_eval(o, r), Catch::Contains("return: mean"));
  experiments::PolicyEvalOptions other = o;
  other.env_id = "LunarLander-v3";
  CHECK_THROWS_WITH(experiments::run_policy_eval(other),
                    Catch::Contains("has observations (8) and 4 actions, but the policy expects (5, 5) and 5"));

  if (!experiments::can_write_video()) {
    WARN("built without OpenCV: video part skipped");
    return;
  }
  o.video_path = (dir.path() / "episodes.mp4").string();
  o.episodes = 1;
  const auto v = experiments::run_policy_eval(o);
  CHECK(v.video_frames == v.episodes[0].length + 1);
  const auto info = experiments::probe_video(o.video_path);
  CHECK(info.frames == v.video_frames);
  CHECK(info.width == 600);
  CHECK(info.height == 150);
}

TEST_CASE("mdqn export/eval: bad inputs give clear errors", "[experiments][eval]") {
  testing::TempDir dir;
  CHECK_THROWS_WITH(experiments::export_run(dir.path().string(), (dir.path() / "p.pt").string()),
                    Catch::Contains("has no config.yaml"));
  experiments::PolicyEvalOptions o;
  o.policy_path = (dir.path() / "missing.pt").string();
  CHECK_THROWS_WITH(experiments::run_policy_eval(o), Catch::Contains("cannot load policy"));
  o.episodes = 0;
  CHECK_THROWS_WITH(experiments::run_policy_eval(o), Catch::Contains("--episodes must be >= 1, got 0"));
}

TEST_CASE("Video: LunarLander frames render at 600x400 and every frame reaches the file", "[experiments][eval]") {
  if (!experiments::can_write_video() || !envs::lunar::can_render()) {
    WARN("built without OpenCV: skipped");
    return;
  }
  testing::TempDir dir;
  envs::LunarLander env;
  CHECK_THROWS_WITH(envs::lunar::render_rgb(env), Catch::Contains("call reset() before rendering"));
  env.reset(3);
  const std::string path = (dir.path() / "lunar.mp4").string();
  std::vector<uint8_t> first;
  {
    experiments::VideoWriter video(path, 600, 400, 30);
    first = envs::lunar::render_rgb(env);
    video.write(first);
    for (int i = 0; i < 9; ++i) {
      env.step(2);  // main engine: the lander moves, so frames differ
      video.write(envs::lunar::render_rgb(env));
    }
    CHECK_THROWS_WITH(video.write(std::vector<uint8_t>(10)), Catch::Contains("frame must have 720000 bytes"));
  }
  CHECK(first.size() == 600u * 400u * 3u);
  CHECK(envs::lunar::render_rgb(env) != first);
  const auto info = experiments::probe_video(path);
  CHECK(info.frames == 10);
  CHECK(info.width == 600);
  CHECK(info.height == 400);
}
