// CartPole-v1: the contract, options, physics facts, the heuristic, the render, and bit parity with
// traces recorded from Gymnasium 1.4 (scripts/parity/cartpole_traces.py): a committed golden file
// and a live run on fresh seeds (scripts/parity/check_cartpole.sh).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "envs/cartpole/cartpole.h"
#include "envs/registry.h"

using mdqn::envs::CartPole;
using mdqn::envs::CartPoleOptions;
using mdqn::envs::StepResult;

namespace {

template <class T>
bool same_bits(T a, T b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

// ---- trace replay (format: scripts/parity/cartpole_traces.py) ----

struct ParityStats {
  int64_t resets = 0, episodes = 0, steps = 0, values = 0, truncations = 0, steps_after_termination = 0;
  int64_t masked_episodes = 0;
  std::string first_failure;
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> t;
  std::istringstream is(line);
  for (std::string w; is >> w;) t.push_back(w);
  return t;
}

double num(const std::string& s) {
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);  // repr() text: strtod gives back the exact double
  if (!end || *end != '\0') throw std::runtime_error("cartpole trace: not a number: '" + s + "'");
  return v;
}

class TraceReplay {
 public:
  ParityStats stats;

  void fail(const std::string& what) {
    if (stats.first_failure.empty()) stats.first_failure = what;
  }

  void compare_state(const CartPole& env, const std::vector<std::string>& t, size_t at, const std::string& where) {
    for (size_t i = 0; i < 4; ++i) {
      ++stats.values;
      if (!same_bits(env.state()[i], num(t.at(at + i))))
        fail(where + ": state[" + std::to_string(i) + "] " + std::to_string(env.state()[i]) + " vs upstream " + t.at(at + i));
    }
  }

  void compare_obs(const std::vector<float>& obs, const std::vector<std::string>& t, size_t at, const std::string& where) {
    if (t.size() - at != obs.size()) {
      fail(where + ": observation has " + std::to_string(obs.size()) + " values, upstream " + std::to_string(t.size() - at));
      return;
    }
    for (size_t i = 0; i < obs.size(); ++i) {
      ++stats.values;
      if (!same_bits(obs[i], static_cast<float>(num(t[at + i]))))
        fail(where + ": obs[" + std::to_string(i) + "] " + std::to_string(obs[i]) + " vs upstream " + t[at + i]);
    }
  }

  void run(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot open " + path + " (regenerate with scripts/parity/cartpole_traces.py)");
    CartPole plain;
    std::unique_ptr<CartPole> env;
    std::string where;
    bool terminated = false;
    int64_t step_no = 0;
    for (std::string line; std::getline(in, line);) {
      if (line.empty() || line[0] == '#') continue;
      const auto t = split(line);
      if (t[0] == "R") {
        ++stats.resets;
        where = "reset seed " + t.at(1);
        const std::vector<float> obs = plain.reset(std::stoull(t.at(1)));
        compare_obs(obs, {t.begin(), t.begin() + 6}, 2, where);
        compare_state(plain, t, 6, where);
      } else if (t[0] == "E") {
        ++stats.episodes;
        mdqn::envs::EnvOptions options;
        for (size_t i = 4; i < t.size(); ++i) {
          const auto eq = t[i].find('=');
          options[t[i].substr(0, eq)] = t[i].substr(eq + 1);
        }
        if (options.count("masked_velocity")) ++stats.masked_episodes;
        env = std::make_unique<CartPole>(mdqn::envs::parse_cartpole_options(options));
        where = "episode seed " + t.at(1) + " " + t.at(2) + (t.size() > 4 ? " " + line.substr(line.find(t[4])) : "");
        std::vector<float> obs = env->reset(std::stoull(t.at(1)));
        terminated = false;
        step_no = 0;
        std::string o_line;
        std::getline(in, o_line);
        const auto o = split(o_line);
        if (o.empty() || o[0] != "O") throw std::runtime_error("cartpole trace: E without O in " + path);
        compare_obs(obs, {o.begin(), o.end() - 4}, 1, where + " reset");
        compare_state(*env, o, o.size() - 4, where + " reset");
      } else if (t[0] == "S") {
        if (!env) throw std::runtime_error("cartpole trace: S before E in " + path);
        ++stats.steps;
        ++step_no;
        if (terminated) ++stats.steps_after_termination;
        const std::string at = where + " step " + std::to_string(step_no);
        const StepResult r = env->step(std::stoll(t.at(1)));
        ++stats.values;
        if (!same_bits(r.reward, num(t.at(2)))) fail(at + ": reward " + std::to_string(r.reward) + " vs upstream " + t[2]);
        if (r.terminated != (t.at(3) == "1") || r.truncated != (t.at(4) == "1"))
          fail(at + ": flags " + std::to_string(r.terminated) + std::to_string(r.truncated) + " vs upstream " + t[3] + t[4]);
        if (r.truncated) ++stats.truncations;
        terminated = terminated || r.terminated;
        compare_state(*env, t, 5, at);
        compare_obs(r.observation, t, 9, at);
      } else {
        throw std::runtime_error("cartpole trace: unknown line '" + line + "' in " + path);
      }
    }
  }
};

void report(const char* what, const ParityStats& st) {
  std::cout << "cartpole parity (" << what << "): " << st.resets << " resets, " << st.episodes << " episodes ("
            << st.masked_episodes << " masked), " << st.steps << " steps (" << st.truncations << " truncations, "
            << st.steps_after_termination << " after termination), " << st.values << " values compared bit for bit"
            << (st.first_failure.empty() ? ", all identical" : ", first difference: " + st.first_failure) << "\n";
}

int64_t run_heuristic_episode(CartPole& env, uint64_t seed) {
  std::vector<float> obs = env.reset(seed);
  for (int64_t n = 1;; ++n) {
    const StepResult r = env.step(env.heuristic_action(obs));
    obs = r.observation;
    if (r.terminated) return -n;
    if (r.truncated) return n;
  }
}

}  // namespace

TEST_CASE("CartPole-v1: registered with 4 observations, 2 actions and upstream's constants", "[envs][cartpole]") {
  auto env = mdqn::envs::make("CartPole-v1");
  CHECK(env->id() == "CartPole-v1");
  CHECK(env->observation_shape() == std::vector<int64_t>{4});
  CHECK(env->num_actions() == 2);
  CHECK(env->action_names() == std::vector<std::string>{"push_left", "push_right"});
  CHECK(env->reset(0).size() == 4);
  CHECK_THROWS_WITH(env->step(2), Catch::Contains("CartPole-v1: invalid action 2"));
  CHECK_THROWS_AS(env->step(-1), std::invalid_argument);
  // 12 degrees and the derived constants as upstream computes them.
  CHECK(mdqn::envs::cartpole::kThetaThresholdRadians == 12 * 2 * M_PI / 360);
  CHECK(mdqn::envs::cartpole::kThetaThresholdRadians == Approx(0.20943951023931953).epsilon(1e-15));
  CHECK(mdqn::envs::cartpole::kTotalMass == 0.1 + 1.0);
  CHECK(mdqn::envs::cartpole::kPoleMassLength == 0.1 * 0.5);
}

TEST_CASE("CartPole-v1: bad options name the key, unknown options are refused", "[envs][cartpole]") {
  using mdqn::envs::make;
  CHECK_THROWS_AS(make("CartPole-v1", {{"masked_velocty", "true"}}), mdqn::envs::EnvOptionError);
  CHECK_THROWS_WITH(make("CartPole-v1", {{"masked_velocty", "true"}}),
                    Catch::Contains("masked_velocty") && Catch::Contains("unknown key"));
  CHECK_THROWS_WITH(make("CartPole-v1", {{"masked_velocity", "yes"}}),
                    Catch::Contains("masked_velocity") && Catch::Contains("got 'yes'"));
  CHECK_THROWS_WITH(make("CartPole-v1", {{"max_episode_steps", "0"}}),
                    Catch::Contains("max_episode_steps") && Catch::Contains("got '0'"));
  CHECK_THROWS_WITH(make("CartPole-v1", {{"reset_low", "0.1"}, {"reset_high", "0.0"}}), Catch::Contains("reset_high"));
  try {
    make("CartPole-v1", {{"max_episode_steps", "x"}, {"sutton_barto_reward", "2"}});
    FAIL("expected EnvOptionError");
  } catch (const mdqn::envs::EnvOptionError& e) {
    CHECK(e.issues().size() == 2);  // every problem at once
  }
  auto env = make("CartPole-v1", {{"masked_velocity", "true"}, {"max_episode_steps", "200"}, {"sutton_barto_reward", "false"}});
  CHECK(env->observation_shape() == std::vector<int64_t>{2});
}

TEST_CASE("CartPole-v1: step before reset is refused", "[envs][cartpole]") {
  CartPole env;
  CHECK_THROWS_WITH(env.step(1), Catch::Contains("before reset"));
  CHECK_THROWS_AS(env.step(0), std::logic_error);
}

TEST_CASE("CartPole-v1: the reset draw is uniform(-0.05, 0.05) from default_rng(seed)", "[envs][cartpole]") {
  CartPole env;
  const std::vector<float> obs = env.reset(42);
  mdqn::envs::NumpyRng rng(42);
  for (int i = 0; i < 4; ++i) {
    const double v = rng.uniform(-0.05, 0.05);
    CHECK(same_bits(env.state()[i], v));
    CHECK(same_bits(obs[i], static_cast<float>(v)));
    CHECK(std::abs(v) < 0.05);
  }
  // Same seed, same start; an unseeded reset continues the generator.
  CHECK(env.reset(42) == obs);
  const std::vector<float> next = env.reset_unseeded();
  for (int i = 0; i < 4; ++i) CHECK(same_bits(env.state()[i], rng.uniform(-0.05, 0.05)));
  CHECK(next != obs);
}

TEST_CASE("CartPole-v1: one Euler step follows the cart-pole equations", "[envs][cartpole]") {
  CartPole env;
  env.reset(7);
  const auto s = env.state();
  const StepResult r = env.step(1);
  // The equations written independently of the env (same evaluation order, so the same bits).
  const double g = 9.8, mp = 0.1, mt = 1.1, l = 0.5, f = 10.0, tau = 0.02;
  const double c = std::cos(s[2]), sn = std::sin(s[2]);
  const double temp = (f + mp * l * (s[3] * s[3]) * sn) / mt;
  const double tacc = (g * sn - c * temp) / (l * (4.0 / 3.0 - mp * (c * c) / mt));
  const double xacc = temp - mp * l * tacc * c / mt;
  CHECK(same_bits(env.state()[0], s[0] + tau * s[1]));
  CHECK(same_bits(env.state()[1], s[1] + tau * xacc));
  CHECK(same_bits(env.state()[2], s[2] + tau * s[3]));
  CHECK(same_bits(env.state()[3], s[3] + tau * tacc));
  CHECK(r.reward == 1.0);
  CHECK_FALSE(r.terminated);
  CHECK_FALSE(r.truncated);
  CHECK(r.observation == std::vector<float>{static_cast<float>(env.state()[0]), static_cast<float>(env.state()[1]),
                                            static_cast<float>(env.state()[2]), static_cast<float>(env.state()[3])});
  CHECK(env.state()[1] > s[1]);  // pushed right
}

TEST_CASE("CartPole-v1: masked_velocity shows only cart position and pole angle", "[envs][cartpole]") {
  CartPoleOptions o;
  o.masked_velocity = true;
  CartPole masked(o);
  CartPole full;
  const std::vector<float> m0 = masked.reset(3), f0 = full.reset(3);
  REQUIRE(m0.size() == 2);
  CHECK(m0 == std::vector<float>{f0[0], f0[2]});
  for (int k = 0; k < 20; ++k) {
    const StepResult a = masked.step(k % 2), b = full.step(k % 2);
    CHECK(a.observation == std::vector<float>{b.observation[0], b.observation[2]});
    CHECK(a.reward == b.reward);
    CHECK(a.terminated == b.terminated);
  }
}

TEST_CASE("CartPole-v1: after termination the reward is 0 and the physics goes on", "[envs][cartpole]") {
  CartPole env;
  env.reset(0);
  StepResult r;
  int64_t n = 0;
  do {
    r = env.step(1);  // always right: the pole falls left within a few dozen steps
    ++n;
  } while (!r.terminated && n < 500);
  REQUIRE(r.terminated);
  CHECK(r.reward == 1.0);  // the terminating step still pays, as upstream
  const auto before = env.state();
  const StepResult after = env.step(1);
  CHECK(after.reward == 0.0);
  CHECK(after.terminated);
  CHECK(env.state() != before);
  CHECK(env.elapsed_steps() == n + 1);

  CartPoleOptions o;
  o.sutton_barto_reward = true;
  CartPole sb(o);
  sb.reset(0);
  for (int64_t k = 1; k < n; ++k) CHECK(sb.step(1).reward == 0.0);
  CHECK(sb.step(1).reward == -1.0);  // the terminating step
  CHECK(sb.step(1).reward == -1.0);  // and after it
}

TEST_CASE("CartPole-v1: the heuristic holds the pole until truncation at 500", "[envs][cartpole]") {
  CartPole env;
  REQUIRE(env.has_heuristic());
  for (uint64_t seed = 0; seed < 100; ++seed) {
    INFO("seed " << seed);
    CHECK(run_heuristic_episode(env, seed) == 500);
  }
  CartPoleOptions o;
  o.masked_velocity = true;
  o.max_episode_steps = 300;
  CartPole masked(o);
  for (uint64_t seed = 0; seed < 10; ++seed) CHECK(run_heuristic_episode(masked, seed) == 300);
}

TEST_CASE("CartPole-v1: the top view draws the cart at x and the pole leaning with theta", "[envs][cartpole][render]") {
  CartPole env;
  REQUIRE(env.has_rgb_render());
  CHECK_THROWS_AS(env.render_rgb_image(), std::logic_error);  // before reset
  env.reset(0);
  const auto img = env.render_rgb_image();
  REQUIRE(img.width == 600);
  REQUIRE(img.height == 400);
  REQUIRE(img.pixels.size() == 600u * 400u * 3u);
  auto px = [&](int x, int row) { return &img.pixels[(static_cast<size_t>(row) * 600 + x) * 3]; };
  const int cart_x = static_cast<int>(env.state()[0] * 125 + 300);
  // Rows count from the top: y pixels up from the bottom edge is row 399 - y. The cart (black)
  // covers y 85..114, the track line y 100 across the width; the rest is white.
  CHECK(px(cart_x, 399 - 90)[0] == 0);
  CHECK(px(cart_x + 30, 399 - 100)[0] == 0);
  CHECK(px(cart_x + 30, 399 - 99)[0] == 255);
  CHECK(px(5, 399 - 100)[0] == 0);
  CHECK(px(5, 5)[0] == 255);
  // The pole (brown) above the pivot, near vertical at reset.
  const uint8_t* pole = px(cart_x, 400 - 1 - 180);
  CHECK((pole[0] == 202 && pole[1] == 152 && pole[2] == 101));
  const uint8_t* axle = px(cart_x, 400 - 1 - 107);
  CHECK((axle[0] == 129 && axle[1] == 132 && axle[2] == 203));
}

TEST_CASE("CartPole-v1: golden upstream traces are bit-identical", "[envs][cartpole][parity]") {
  TraceReplay replay;
  replay.run(std::string(MDQN_SOURCE_DIR) + "/tests/envs/data/cartpole_golden.txt");
  report("golden", replay.stats);
  INFO(replay.stats.first_failure);
  CHECK(replay.stats.first_failure.empty());
  CHECK(replay.stats.resets == 108);
  CHECK(replay.stats.episodes == 16);
  CHECK(replay.stats.masked_episodes == 2);
  CHECK(replay.stats.truncations >= 3);  // 500 (default), 150 (masked), 40
  CHECK(replay.stats.steps_after_termination > 0);
}

TEST_CASE("CartPole-v1: live bit parity against fresh upstream traces", "[.][cartpole-live][envs][cartpole][parity]") {
  // Driven by scripts/parity/check_cartpole.sh, which records a trace for fresh seeds and points
  // MDQN_CARTPOLE_TRACE at it.
  const char* path = std::getenv("MDQN_CARTPOLE_TRACE");
  if (!path) {
    WARN("MDQN_CARTPOLE_TRACE not set: run scripts/parity/check_cartpole.sh");
    return;
  }
  TraceReplay replay;
  replay.run(path);
  report("live", replay.stats);
  INFO(replay.stats.first_failure);
  CHECK(replay.stats.first_failure.empty());
  CHECK(replay.stats.episodes > 0);
}
