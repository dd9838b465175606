#include "envs/pendulum.h"

#include <algorithm>
#include <cmath>

#include <torch/torch.h>

namespace cdm::envs {

Pendulum::Pendulum(const EnvOptions& options) : reset_noise_(options.reset_noise) {
  spec_.name = "pendulum";
  spec_.obs_dim = 3;
  spec_.act_dim = 1;
  spec_.state_dim = 2;
  spec_.act_low = {-kMaxTorque};
  spec_.act_high = {kMaxTorque};
  spec_.max_episode_steps = 200;
  spec_.dt = kDt;
}

double Pendulum::angle_normalize(double x) {
  constexpr double two_pi = 2.0 * M_PI;
  const double y = x + M_PI;
  return y - two_pi * std::floor(y / two_pi) - M_PI;
}

void Pendulum::reset_into(double* obs) {
  theta_ = rng_.uniform(-M_PI, M_PI) * reset_noise_;
  theta_dot_ = rng_.uniform(-1.0, 1.0) * reset_noise_;
  steps_ = 0;
  observe(obs);
}

StepInfo Pendulum::step_into(const double* action, double* obs) {
  const double u = std::clamp(action[0], -kMaxTorque, kMaxTorque);
  const double th = angle_normalize(theta_);
  const double cost = th * th + 0.1 * theta_dot_ * theta_dot_ + 0.001 * u * u;
  double new_dot = theta_dot_ + (3.0 * kGravity / (2.0 * kLength) * std::sin(theta_) +
                                 3.0 / (kMass * kLength * kLength) * u) * kDt;
  new_dot = std::clamp(new_dot, -kMaxSpeed, kMaxSpeed);
  theta_ = theta_ + new_dot * kDt;
  theta_dot_ = new_dot;
  ++steps_;
  observe(obs);
  return {-cost, false, false};
}

void Pendulum::observe(double* obs) const {
  obs[0] = std::cos(theta_);
  obs[1] = std::sin(theta_);
  obs[2] = theta_dot_;
}

void Pendulum::set_state(const std::vector<double>& s) {
  check_state(spec_.name, s, 2);
  theta_ = s[0];
  theta_dot_ = s[1];
}

torch::Tensor Pendulum::reward(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor&) const {
  // atan2 lies in [-π, π], where the floor-mod normalisation is the identity
  // up to the sign at ±π, which the square removes.
  const auto th = torch::atan2(obs.select(1, 1), obs.select(1, 0));
  const auto th_dot = obs.select(1, 2);
  const auto u = act.select(1, 0).clamp(-kMaxTorque, kMaxTorque);
  return -(th * th + 0.1 * th_dot * th_dot + 0.001 * u * u);
}

torch::Tensor Pendulum::terminated(const torch::Tensor& next_obs) const {
  return torch::zeros({next_obs.size(0)}, next_obs.options().dtype(torch::kBool));
}

void Pendulum::snapshot(ByteWriter& out) const {
  out.put(theta_);
  out.put(theta_dot_);
  out.put(steps_);
  out.put(rng_);
}

void Pendulum::restore(ByteReader& in) {
  const auto theta = in.get<double>(), theta_dot = in.get<double>();
  const auto steps = in.get<int>();
  check_state(spec_.name, {theta, theta_dot}, 2);
  in.get(rng_);
  theta_ = theta;
  theta_dot_ = theta_dot;
  steps_ = steps;
}

}  // namespace cdm::envs
