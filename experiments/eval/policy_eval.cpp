// Greedy evaluation of an exported TorchScript policy, with its window and an optional video.
#include "experiments/eval/policy_eval.h"

#include <torch/script.h>

#include <chrono>
#include <iomanip>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "core/episode_loop.h"
#include "envs/registry.h"
#include "experiments/eval/video_writer.h"
#include "experiments/tables/json_value.h"
#include "models/export/policy_export.h"

namespace mdqn::experiments {
namespace {

std::string shape_str(const std::vector<int64_t>& s) {
  std::string r = "(";
  for (size_t i = 0; i < s.size(); ++i) r += (i ? ", " : "") + std::to_string(s[i]);
  return r + ")";
}

const JsonValue& member(const JsonValue& root, const std::string& key, JsonValue::Type type, const std::string& path) {
  const JsonValue* v = root.find(key);
  if (!v || v->type() != type)
    throw std::runtime_error("policy '" + path + "': metadata key '" + key + "' must be a " + type_name(type) + ", got " +
                             (v ? type_name(v->type()) : "nothing"));
  return *v;
}

// The registered envs whose RGB render works in this build, each asked through a default-made
// instance (only on the error path; an env that cannot be made here is left out).
std::string envs_with_rgb_render() {
  std::string ids;
  for (const std::string& id : envs::registered_ids()) {
    try {
      if (envs::make(id)->has_rgb_render()) ids += (ids.empty() ? "" : ", ") + id;
    } catch (const std::exception&) {
    }
  }
  return ids.empty() ? "none in this build" : ids;
}

// RGB frame of the env's current state; every frame of a video must keep the first one's size.
std::vector<uint8_t> render(const envs::Env& env, int width, int height) {
  envs::RgbImage image = env.render_rgb_image();
  if (image.width != width || image.height != height)
    throw std::runtime_error("--video: env " + env.id() + " rendered " + std::to_string(image.width) + "x" +
                             std::to_string(image.height) + " after " + std::to_string(width) + "x" +
                             std::to_string(height));
  return std::move(image.pixels);
}

}  // namespace

PolicyMetadata load_policy_metadata(const std::string& path) {
  const JsonValue root = parse_json(models::read_policy_metadata(path), path + ":" + models::kPolicyMetadataFile);
  PolicyMetadata m;
  m.env_id = member(root, "env_id", JsonValue::Type::kString, path).as_string();
  for (const auto& [k, v] : member(root, "env_options", JsonValue::Type::kObject, path).as_object()) {
    if (!v.is_string()) throw std::runtime_error("policy '" + path + "': env option '" + k + "' must be a string");
    m.env_options[k] = v.as_string();
  }
  for (const auto& d : member(root, "obs_shape", JsonValue::Type::kArray, path).as_array())
    m.obs_shape.push_back(static_cast<int64_t>(d.as_number()));
  m.sequence_length = static_cast<int64_t>(member(root, "sequence_length", JsonValue::Type::kNumber, path).as_number());
  m.num_actions = static_cast<int64_t>(member(root, "num_actions", JsonValue::Type::kNumber, path).as_number());
  m.encoder = member(member(root, "model", JsonValue::Type::kObject, path), "encoder", JsonValue::Type::kString, path).as_string();
  if (m.sequence_length < 1 || m.num_actions < 1 || m.obs_shape.empty())
    throw std::runtime_error("policy '" + path + "': metadata has sequence_length " + std::to_string(m.sequence_length) +
                             ", num_actions " + std::to_string(m.num_actions) + ", obs_shape " + shape_str(m.obs_shape) +
                             " (expected positive sizes)");
  return m;
}

PolicyEvalResult run_policy_eval(const PolicyEvalOptions& o) {
  if (o.episodes < 1) throw std::invalid_argument("--episodes must be >= 1, got " + std::to_string(o.episodes));
  if (!(o.fps > 0)) throw std::invalid_argument("--fps must be > 0, got " + std::to_string(o.fps));
  PolicyEvalResult r;
  r.metadata = load_policy_metadata(o.policy_path);
  const PolicyMetadata& m = r.metadata;
  r.env_id = o.env_id.empty() ? m.env_id : o.env_id;
  const auto env = envs::make(r.env_id, o.env_options_given || r.env_id != m.env_id ? o.env_options : m.env_options);
  if (env->observation_shape() != m.obs_shape || env->num_actions() != m.num_actions)
    throw std::invalid_argument("--env " + r.env_id + " has observations " + shape_str(env->observation_shape()) + " and " +
                                std::to_string(env->num_actions()) + " actions, but the policy expects " +
                                shape_str(m.obs_shape) + " and " + std::to_string(m.num_actions) + " (trained on " +
                                m.env_id + ")");
  std::unique_ptr<VideoWriter> video;
  if (!o.video_path.empty()) {
    if (!env->has_rgb_render())
      throw std::invalid_argument("--video: env " + r.env_id + " has no RGB render yet (videos: " +
                                  envs_with_rgb_render() + ")");
    env->reset(o.seed);  // a renderer needs a scene; the episodes reset again
    const envs::RgbImage first = env->render_rgb_image();
    r.video_width = first.width;
    r.video_height = first.height;
    video = std::make_unique<VideoWriter>(o.video_path, r.video_width, r.video_height, o.fps);
  }
  torch::jit::Module policy = torch::jit::load(o.policy_path, torch::kCPU);
  policy.eval();
  torch::NoGradGuard no_grad;
  std::vector<int64_t> input_shape = {1, m.sequence_length};
  input_shape.insert(input_shape.end(), m.obs_shape.begin(), m.obs_shape.end());
  core::EpisodeObserver record_video;
  if (video) {
    record_video.after_reset = [&](const envs::Env& e) { video->write(render(e, r.video_width, r.video_height)); };
    record_video.after_step = [&](const envs::Env& e, const envs::StepResult&) {
      video->write(render(e, r.video_width, r.video_height));
    };
  }
  core::EpisodeLoop loop(*env, m.sequence_length, /*zero_pad=*/false, record_video);
  const core::ActionChooser greedy = [&](const std::vector<float>& window) {
    const torch::Tensor obs = torch::from_blob(const_cast<float*>(window.data()), input_shape, torch::kFloat32);
    return policy.forward({obs}).toTensor().argmax(1).item<int64_t>();
  };
  std::vector<double> returns, lengths;
  const auto t0 = std::chrono::steady_clock::now();
  for (int64_t k = 0; k < o.episodes; ++k) {
    r.episodes.push_back(core::run_episode(loop, o.seed + static_cast<uint64_t>(k), greedy));
    returns.push_back(r.episodes.back().episode_return);
    lengths.push_back(static_cast<double>(r.episodes.back().length));
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (video) {
    video->close();
    r.video_frames = video->frames();
  }
  r.returns = series_stats(returns);
  r.lengths = series_stats(lengths);
  return r;
}

std::string format_policy_eval(const PolicyEvalOptions& o, const PolicyEvalResult& r) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(2);
  os << r.env_id << ", policy " << o.policy_path << " (" << r.metadata.encoder << ", T = " << r.metadata.sequence_length
     << ", greedy), " << r.episodes.size() << " episodes, seeds " << o.seed << ".." << o.seed + r.episodes.size() - 1
     << "\n";
  os << "  return: mean " << r.returns.mean << "  std " << r.returns.std << "  min " << r.returns.min << "  max "
     << r.returns.max << "\n";
  os << "  length: mean " << r.lengths.mean << "  std " << r.lengths.std << "  min " << r.lengths.min << "  max "
     << r.lengths.max << "\n";
  if (!o.video_path.empty())
    os << "  video: " << o.video_path << " (" << r.video_frames << " frames, " << r.video_width << "x" << r.video_height
       << ", " << o.fps << " fps)\n";
  return os.str();
}

}  // namespace mdqn::experiments
