#include "envs/highway/highway_env.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mdqn::envs::highway {

HighwayEnv::HighwayEnv(HighwayConfig config) : config_(std::move(config)), rng_(0), road_(config_.lanes_count) {}

std::vector<std::string> HighwayEnv::action_names() const {
  return {"LANE_LEFT", "IDLE", "LANE_RIGHT", "FASTER", "SLOWER"};
}

std::vector<float> HighwayEnv::reset(uint64_t seed) {
  rng_ = NumpyRng(seed);
  return reset_unseeded();
}

std::vector<float> HighwayEnv::reset_unseeded() {
  time_ = 0;
  frames_ = 0;
  terms_ = {};
  build_scene();
  has_scene_ = true;
  return observe();
}

void HighwayEnv::build_scene() {
  // Vehicle.create_random: each vehicle is placed ahead of every vehicle spawned so far,
  // whatever its lane. Draw order per vehicle: lane, speed (traffic), spacing jitter, then delta.
  road_ = Road(config_.lanes_count);
  const int n = config_.lanes_count;
  const double lane_factor = std::exp(-5.0 / 40.0 * n);
  auto place = [&](double spacing, double speed) {
    const double default_spacing = 12 + 1.0 * speed;
    const double offset = spacing * default_spacing * lane_factor;
    double x0 = 3 * offset;
    if (!road_.vehicles().empty()) {
      x0 = road_.vehicles()[0].x;
      for (const Vehicle& v : road_.vehicles()) x0 = std::max(x0, v.x);
    }
    return x0 + offset * rng_.uniform(0.9, 1.1);
  };
  const int ego_lane = config_.initial_lane_id >= 0 ? config_.initial_lane_id : static_cast<int>(rng_.integers(0, n));
  const double ego_speed = 25.0;
  const double ego_x = place(config_.ego_spacing, ego_speed);
  road_.spawn(true, ego_x, static_cast<double>(ego_lane * 4), ego_speed);
  for (int k = 0; k < config_.vehicles_count; ++k) {
    const int lane = static_cast<int>(rng_.integers(0, n));
    const double speed = rng_.uniform(0.7 * k::kSpeedLimit, 0.8 * k::kSpeedLimit);
    const double x = place(1 / config_.vehicles_density, speed);
    Vehicle& v = road_.spawn(false, x, static_cast<double>(lane * 4), speed);
    v.delta = rng_.uniform(3.5, 4.5);
    v.check_collisions = false;  // highway-fast: only the ego checks collisions (quirk Q11)
  }
}

StepResult HighwayEnv::step(int64_t action) {
  check_action(id(), action, num_actions());
  if (!has_scene_) throw std::logic_error("highway-fast-v0: step() called before reset()");
  time_ += 1 / config_.policy_frequency;  // before simulating, as upstream
  const int frames = config_.frames_per_step();
  const double dt = 1 / config_.simulation_frequency;
  for (int f = 0; f < frames; ++f) {
    if (frames_ % frames == 0) road_.apply_meta_action(static_cast<MetaAction>(action));
    road_.act();
    road_.step(dt);
    ++frames_;
  }
  StepResult r;
  r.observation = observe();
  r.reward = reward();
  const Vehicle& e = road_.vehicles()[0];
  r.terminated = e.crashed || (config_.offroad_terminal && terms_.on_road == 0.0);
  r.truncated = time_ >= config_.duration;
  return r;
}

namespace {
double lmap(double v, double x0, double x1, double y0, double y1) { return y0 + (v - x0) * (y1 - y0) / (x1 - x0); }
}  // namespace

std::vector<float> HighwayEnv::observe() const {
  // KinematicObservation defaults: features presence, x, y, vx, vy; 5 rows; ego row absolute,
  // others relative, sorted by |longitudinal distance|, nothing behind 2 lengths.
  const std::vector<Vehicle>& vs = road_.vehicles();
  const Vehicle& e = vs[0];
  struct Candidate {
    double key;
    size_t index;
  };
  Candidate cands[128];  // vehicles_count <= 100 (highway_config.cpp) bounds the candidates
  size_t n_cands = 0;
  for (size_t j = 1; j < vs.size(); ++j) {
    const double dx = vs[j].x - e.x, dy = vs[j].y - e.y;
    if (std::sqrt(dx * dx + dy * dy) < 5.0 * k::kMaxSpeed && -2 * k::kLength < vs[j].x - e.x) {
      if (n_cands < 128) cands[n_cands++] = {std::abs(vs[j].x - e.x), j};
    }
  }
  std::stable_sort(cands, cands + n_cands, [](const Candidate& a, const Candidate& b) { return a.key < b.key; });
  const size_t rows = std::min<size_t>(n_cands, 4);
  double table[5][5] = {};
  table[0][0] = 1;
  table[0][1] = e.x;
  table[0][2] = e.y;
  table[0][3] = e.vx;
  table[0][4] = e.vy;
  for (size_t r = 0; r < rows; ++r) {
    const Vehicle& u = vs[cands[r].index];
    table[r + 1][0] = 1;
    table[r + 1][1] = u.x - e.x;
    table[r + 1][2] = u.y - e.y;
    table[r + 1][3] = u.vx - e.vx;
    table[r + 1][4] = u.vy - e.vy;
  }
  const double y_range = k::kLaneWidth * config_.lanes_count;
  const double lo[5] = {0, -5.0 * k::kMaxSpeed, -y_range, -2 * k::kMaxSpeed, -2 * k::kMaxSpeed};
  const double hi[5] = {0, 5.0 * k::kMaxSpeed, y_range, 2 * k::kMaxSpeed, 2 * k::kMaxSpeed};
  std::vector<float> obs(25, 0.0f);
  for (size_t r = 0; r <= rows; ++r) {
    obs[r * 5] = static_cast<float>(table[r][0]);
    for (int c = 1; c < 5; ++c) {
      const double v = std::min(std::max(lmap(table[r][c], lo[c], hi[c], -1, 1), -1.0), 1.0);
      obs[r * 5 + static_cast<size_t>(c)] = static_cast<float>(v);
    }
  }
  return obs;
}

double HighwayEnv::reward() {
  const Vehicle& e = road_.vehicles()[0];
  terms_.collision = e.crashed ? 1.0 : 0.0;
  terms_.right_lane = static_cast<double>(e.target_lane) / std::max(config_.lanes_count - 1, 1);  // target lane (Q6)
  const double forward_speed = e.speed * e.cos_h;
  const double scaled = lmap(forward_speed, config_.reward_speed_range[0], config_.reward_speed_range[1], 0, 1);
  terms_.high_speed = std::min(std::max(scaled, 0.0), 1.0);
  terms_.on_road = road_.on_lane(e.lane, e.x, e.y, 0.0) ? 1.0 : 0.0;
  // Python's sum() over the terms in insertion order; on_road has weight 0 (no config key).
  double raw = 0.0;
  raw = raw + config_.collision_reward * terms_.collision;
  raw = raw + config_.right_lane_reward * terms_.right_lane;
  raw = raw + config_.high_speed_reward * terms_.high_speed;
  raw = raw + 0.0 * terms_.on_road;
  if (config_.normalize_reward)
    raw = lmap(raw, config_.collision_reward, config_.high_speed_reward + config_.right_lane_reward, 0, 1);
  return raw * terms_.on_road;
}

}  // namespace mdqn::envs::highway
