#include "tests/envs/highway_trace.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "envs/highway/highway_env.h"

namespace mdqn::test {

namespace {
std::vector<float> read_floats(std::istringstream& is, size_t n, const std::string& where) {
  std::vector<float> v(n);
  for (size_t i = 0; i < n; ++i) {
    double d = 0;
    if (!(is >> d)) throw std::runtime_error(where + ": expected " + std::to_string(n) + " observation values");
    v[i] = static_cast<float>(d);
  }
  return v;
}
}  // namespace

HighwayTraces read_highway_traces(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot open trace file " + path);
  HighwayTraces traces;
  std::vector<HighwayTraceEpisode>& eps = traces.episodes;
  std::string line;
  for (int no = 1; std::getline(f, line); ++no) {
    if (line.empty() || line[0] == '#') continue;
    const std::string where = path + ":" + std::to_string(no);
    std::istringstream is(line);
    std::string tag;
    is >> tag;
    if (tag == "C") {
      for (std::string kv; is >> kv;) {
        const auto eq = kv.find('=');
        if (eq == std::string::npos) throw std::runtime_error(where + ": expected key=value, got '" + kv + "'");
        traces.options[kv.substr(0, eq)] = kv.substr(eq + 1);
      }
    } else if (tag == "E") {
      HighwayTraceEpisode e;
      size_t n = 0;
      if (!(is >> e.seed >> e.policy >> n)) throw std::runtime_error(where + ": expected 'E <seed> <policy> <steps>'");
      e.steps.reserve(n);
      eps.push_back(std::move(e));
    } else if (tag == "O" && !eps.empty()) {
      eps.back().reset_obs = read_floats(is, 25, where);
    } else if (tag == "S" && !eps.empty()) {
      HighwayTraceStep s;
      int term = 0, trunc = 0;
      if (!(is >> s.action >> s.reward >> term >> trunc >> s.x >> s.y >> s.heading >> s.speed))
        throw std::runtime_error(where + ": expected 'S <action> <reward> <term> <trunc> <x> <y> <heading> <speed> ...'");
      s.terminated = term != 0;
      s.truncated = trunc != 0;
      s.obs = read_floats(is, 25, where);
      eps.back().steps.push_back(std::move(s));
    } else {
      throw std::runtime_error(where + ": unexpected line '" + line.substr(0, 40) + "'");
    }
  }
  return traces;
}

namespace {
struct Checker {
  HighwayParityStats& st;
  double tol;
  std::string context;
  void value(const std::string& name, double got, double want, double& max_diff) {
    const double d = std::abs(got - want);
    ++st.values;
    if (got == want) ++st.exact_values;
    if (d > max_diff) max_diff = d;
    if (!(d <= tol) && st.first_failure.empty()) {
      std::ostringstream os;
      os.precision(17);
      os << context << ": " << name << " = " << got << ", upstream " << want;
      st.first_failure = os.str();
    }
  }
  void obs(const std::vector<float>& got, const std::vector<float>& want) {
    for (size_t i = 0; i < want.size(); ++i) value("obs[" + std::to_string(i) + "]", got[i], want[i], st.max_obs_diff);
  }
};
}  // namespace

HighwayParityStats replay_highway_traces(const HighwayTraces& traces, double tol) {
  HighwayParityStats st;
  envs::highway::HighwayEnv env(envs::highway::highway_config_from_options(traces.options));
  for (const auto& ep : traces.episodes) {
    ++st.episodes;
    Checker c{st, tol, "seed " + std::to_string(ep.seed) + " " + ep.policy + " reset"};
    c.obs(env.reset(ep.seed), ep.reset_obs);
    for (size_t t = 0; t < ep.steps.size(); ++t) {
      const auto& s = ep.steps[t];
      c.context = "seed " + std::to_string(ep.seed) + " " + ep.policy + " step " + std::to_string(t + 1);
      const envs::StepResult r = env.step(s.action);
      ++st.steps;
      const auto& e = env.vehicles()[0];
      c.value("reward", r.reward, s.reward, st.max_reward_diff);
      c.value("ego x", e.x, s.x, st.max_state_diff);
      c.value("ego y", e.y, s.y, st.max_state_diff);
      c.value("ego heading", e.heading, s.heading, st.max_state_diff);
      c.value("ego speed", e.speed, s.speed, st.max_state_diff);
      c.obs(r.observation, s.obs);
      const bool last = t + 1 == ep.steps.size();
      if (r.terminated != s.terminated || r.truncated != s.truncated || (last != (r.terminated || r.truncated))) {
        ++st.flag_mismatches;
        if (st.first_failure.empty()) st.first_failure = c.context + ": terminated/truncated differ from upstream";
      }
    }
  }
  return st;
}

}  // namespace mdqn::test
