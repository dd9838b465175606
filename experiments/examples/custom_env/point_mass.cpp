#include "point_mass.h"

#include <algorithm>
#include <cmath>

namespace {
constexpr double kDt = 0.05, kBound = 4.0;
}

PointMass::PointMass(const cdm::envs::EnvOptions& options) : reset_noise_(options.reset_noise) {
  spec_.name = "point_mass";
  spec_.obs_dim = 2;
  spec_.act_dim = 1;
  spec_.state_dim = 2;
  spec_.act_low = {-1.0};
  spec_.act_high = {1.0};
  spec_.max_episode_steps = 100;
  spec_.dt = kDt;
}

void PointMass::reset_into(double* obs) {
  x_ = reset_noise_ * rng_.uniform(-2.0, 2.0);
  v_ = reset_noise_ * rng_.uniform(-0.5, 0.5);
  steps_ = 0;
  observe(obs);
}

cdm::envs::StepInfo PointMass::step_into(const double* action, double* obs) {
  const double a = std::clamp(action[0], -1.0, 1.0);
  const double reward = -(x_ * x_ + 0.1 * v_ * v_ + 0.001 * a * a);
  v_ += kDt * a;
  x_ += kDt * v_;
  ++steps_;
  observe(obs);
  return {reward, std::abs(x_) > kBound, false};
}

void PointMass::observe(double* obs) const {
  obs[0] = x_;
  obs[1] = v_;
}

void PointMass::set_state(const std::vector<double>& s) {
  cdm::envs::check_state(spec_.name, s, 2);
  x_ = s[0];
  v_ = s[1];
}

torch::Tensor PointMass::reward(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor&) const {
  const auto x = obs.select(1, 0), v = obs.select(1, 1), a = act.select(1, 0).clamp(-1.0, 1.0);
  return -(x.square() + 0.1 * v.square() + 0.001 * a.square());
}

torch::Tensor PointMass::terminated(const torch::Tensor& next_obs) const {
  return next_obs.select(1, 0).abs() > kBound;
}

void PointMass::snapshot(cdm::ByteWriter& out) const {
  out.put(x_);
  out.put(v_);
  out.put(steps_);
  out.put(rng_);
}

void PointMass::restore(cdm::ByteReader& in) {
  const double x = in.get<double>(), v = in.get<double>();
  const int steps = in.get<int>();
  cdm::envs::check_state(spec_.name, {x, v}, 2);
  in.get(rng_);
  x_ = x;
  v_ = v;
  steps_ = steps;
}
