// CartPole-v1: Gymnasium 1.4's cart-pole (Barto, Sutton & Anderson 1983; Florian 2007's equations)
// in float64, operation by operation as upstream evaluates it, built without FMA contraction.
#include "envs/cartpole/cartpole.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include "envs/option_layer.h"

namespace mdqn::envs {

using namespace cartpole;

void CartPoleOptions::visit(fields::FieldVisitor& v) {
  v.field("masked_velocity", masked_velocity,
          "observe only x and theta (shape {2}): the stateless-CartPole memory task; dynamics unchanged");
  v.field("sutton_barto_reward", sutton_barto_reward, "upstream's kwarg: 0 per step, -1 on (and after) termination");
  v.field("max_episode_steps", max_episode_steps, fields::int_range(1, int64_t{1} << 40),
          "TimeLimit: truncated on this agent step after reset");
  v.field("reset_low", reset_low, fields::in_range(-1e6, 1e6), "low bound of the start-state draw (upstream's reset option)");
  v.field("reset_high", reset_high, fields::in_range(-1e6, 1e6), "high bound of that draw; >= reset_low");
  // Upstream's maybe_parse_reset_bounds refuses low > high.
  v.rule("reset_high", reset_low <= reset_high ? std::string()
                                               : "expected a number >= reset_low (" + fields::RealRange::fmt(reset_low) +
                                                     "), got " + fields::RealRange::fmt(reset_high));
}

CartPoleOptions parse_cartpole_options(const EnvOptions& options) {
  CartPoleOptions o;
  read_options("CartPole-v1", options, o);
  return o;
}

CartPole::CartPole(CartPoleOptions options) : options_(options) { check_options("CartPole-v1", options_); }

std::vector<int64_t> CartPole::observation_shape() const {
  if (options_.masked_velocity) return {2};
  return {4};
}

std::vector<std::string> CartPole::action_names() const { return {"push_left", "push_right"}; }

std::vector<float> CartPole::reset(uint64_t seed) {
  rng_.emplace(seed);
  return start_episode();
}

std::vector<float> CartPole::reset_unseeded() {
  if (!rng_) {
    std::random_device rd;
    const uint64_t seed = (static_cast<uint64_t>(rd()) << 32) | rd();
    rng_.emplace(seed);
  }
  return start_episode();
}

std::vector<float> CartPole::start_episode() {
  // uniform(low, high, size=(4,)) is four scalar draws in a row.
  for (double& v : state_) v = rng_->uniform(options_.reset_low, options_.reset_high);
  has_state_ = true;
  steps_beyond_terminated_.reset();
  elapsed_steps_ = 0;
  return observe();
}

std::vector<float> CartPole::observe() const {
  if (options_.masked_velocity) return {static_cast<float>(state_[0]), static_cast<float>(state_[2])};
  return {static_cast<float>(state_[0]), static_cast<float>(state_[1]), static_cast<float>(state_[2]),
          static_cast<float>(state_[3])};
}

StepResult CartPole::step(int64_t action) {
  check_action(id(), action, num_actions());
  if (!has_state_) throw std::logic_error("CartPole-v1: step() called before reset()");
  double x = state_[0], x_dot = state_[1], theta = state_[2], theta_dot = state_[3];
  const double force = action == 1 ? kForceMag : -kForceMag;
  const double costheta = std::cos(theta);
  const double sintheta = std::sin(theta);
  // Left to right, as Python evaluates the expressions.
  const double temp = (force + kPoleMassLength * (theta_dot * theta_dot) * sintheta) / kTotalMass;
  const double thetaacc = (kGravity * sintheta - costheta * temp) /
                          (kLength * (4.0 / 3.0 - kMassPole * (costheta * costheta) / kTotalMass));
  const double xacc = temp - kPoleMassLength * thetaacc * costheta / kTotalMass;
  x = x + kTau * x_dot;
  x_dot = x_dot + kTau * xacc;
  theta = theta + kTau * theta_dot;
  theta_dot = theta_dot + kTau * thetaacc;
  state_ = {x, x_dot, theta, theta_dot};

  StepResult r;
  r.terminated = x < -kXThreshold || x > kXThreshold || theta < -kThetaThresholdRadians || theta > kThetaThresholdRadians;
  if (!r.terminated) {
    r.reward = options_.sutton_barto_reward ? 0.0 : 1.0;
  } else if (!steps_beyond_terminated_) {
    steps_beyond_terminated_ = 0;  // the pole just fell
    r.reward = options_.sutton_barto_reward ? -1.0 : 1.0;
  } else {
    ++*steps_beyond_terminated_;  // upstream warns here; we don't
    r.reward = options_.sutton_barto_reward ? -1.0 : 0.0;
  }
  ++elapsed_steps_;
  r.truncated = elapsed_steps_ >= options_.max_episode_steps;
  r.observation = observe();
  return r;
}

int64_t CartPole::heuristic_action(const std::vector<float>&) const {
  if (!has_state_) throw std::logic_error("CartPole-v1: heuristic_action() called before reset()");
  const auto& s = state_;
  return 1.0 * s[0] + 1.6 * s[1] + 18.0 * s[2] + 3.0 * s[3] > 0.0 ? 1 : 0;
}

}  // namespace mdqn::envs
