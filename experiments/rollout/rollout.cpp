// `mdqn rollout`: scripted-policy episodes over consecutive seeds, with summary statistics.
#include "experiments/rollout/rollout.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "envs/registry.h"
#include "experiments/rollout/policies.h"

namespace mdqn::experiments {

SeriesStats series_stats(const std::vector<double>& v) {
  if (v.empty()) throw std::invalid_argument("series_stats: expected at least one value, got none");
  SeriesStats s;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  double sum = 0.0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  if (v.size() > 1) {
    double ss = 0.0;
    for (double x : v) ss += (x - s.mean) * (x - s.mean);
    s.std = std::sqrt(ss / static_cast<double>(v.size() - 1));
  }
  return s;
}

RolloutResult run_rollout(const RolloutOptions& o) {
  if (o.episodes < 1) throw std::invalid_argument("--episodes: expected an integer >= 1, got " + std::to_string(o.episodes));
  auto env = envs::make(o.env_id, o.env_options);
  auto policy = make_policy(o.policy, *env, o.seed);
  RolloutResult r;
  std::vector<double> returns, lengths;
  const auto t0 = std::chrono::steady_clock::now();
  // A window of one observation: a scripted policy acts on the env's last observation.
  core::EpisodeLoop loop(*env, /*sequence_length=*/1);
  const core::ActionChooser choose = [&policy](const std::vector<float>& obs) { return policy->act(obs); };
  for (int64_t k = 0; k < o.episodes; ++k) {
    r.episodes.push_back(core::run_episode(loop, o.seed + static_cast<uint64_t>(k), choose));
    returns.push_back(r.episodes.back().episode_return);
    lengths.push_back(static_cast<double>(r.episodes.back().length));
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.returns = series_stats(returns);
  r.lengths = series_stats(lengths);
  return r;
}

void write_rollout_csv(const std::string& path, const RolloutResult& result) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("--out: cannot write " + path);
  out << "episode,seed,return,length,terminated,truncated\n" << std::setprecision(17);
  for (const auto& e : result.episodes)
    out << e.episode << ',' << e.seed << ',' << e.episode_return << ',' << e.length << ',' << (e.terminated ? 1 : 0)
        << ',' << (e.truncated ? 1 : 0) << '\n';
  if (!out) throw std::runtime_error("--out: write failed for " + path);
}

std::string format_rollout(const RolloutOptions& o, const RolloutResult& r) {
  int64_t steps = 0, terminated = 0, truncated = 0;
  for (const auto& e : r.episodes) {
    steps += e.length;
    terminated += e.terminated ? 1 : 0;
    truncated += e.truncated ? 1 : 0;
  }
  std::ostringstream os;
  os << std::fixed << std::setprecision(2);
  os << o.env_id << ", policy " << o.policy << ", " << r.episodes.size() << " episodes, seeds " << o.seed << ".."
     << o.seed + r.episodes.size() - 1 << "\n";
  os << "  return: mean " << r.returns.mean << "  std " << r.returns.std << "  min " << r.returns.min << "  max "
     << r.returns.max << "\n";
  os << "  length: mean " << r.lengths.mean << "  std " << r.lengths.std << "  min " << r.lengths.min << "  max "
     << r.lengths.max << "\n";
  os << "  terminated " << terminated << ", truncated " << truncated << "; " << steps << " steps in " << r.seconds
     << " s (" << std::setprecision(0) << (r.seconds > 0 ? static_cast<double>(steps) / r.seconds : 0.0)
     << " steps/s)\n";
  return os.str();
}

}  // namespace mdqn::experiments
