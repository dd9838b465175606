#include "envs/cartpole_continuous.h"

#include <algorithm>
#include <cmath>

#include <spdlog/spdlog.h>
#include <torch/torch.h>

namespace cdm::envs {

CartPoleContinuous::CartPoleContinuous(const EnvOptions& options) : reset_noise_(options.reset_noise) {
  spec_.name = "cartpole_continuous";
  spec_.obs_dim = 4;
  spec_.act_dim = 1;
  spec_.state_dim = 4;
  spec_.act_low = {-1.0};
  spec_.act_high = {1.0};
  spec_.max_episode_steps = 200;
  spec_.dt = kTau;
}

bool CartPoleContinuous::is_terminal(const double* s) {
  return s[0] < -kXThreshold || s[0] > kXThreshold || s[2] < -kThetaThreshold || s[2] > kThetaThreshold;
}

void CartPoleContinuous::reset_into(double* obs) {
  for (double& v : s_) v = rng_.uniform(-0.05, 0.05) * reset_noise_;
  done_ = false;
  warned_ = false;
  steps_ = 0;
  observe(obs);
}

StepInfo CartPoleContinuous::step_into(const double* action, double* obs) {
  const double force = kForceMag * std::clamp(action[0], -1.0, 1.0);
  const double x = s_[0], x_dot = s_[1], theta = s_[2], theta_dot = s_[3];
  const double cos_t = std::cos(theta), sin_t = std::sin(theta);
  const double temp = (force + kPoleMassLength * (theta_dot * theta_dot) * sin_t) / kTotalMass;
  const double theta_acc =
      (kGravity * sin_t - cos_t * temp) / (kHalfLength * (4.0 / 3.0 - kMassPole * (cos_t * cos_t) / kTotalMass));
  const double x_acc = temp - kPoleMassLength * theta_acc * cos_t / kTotalMass;
  s_[0] = x + kTau * x_dot;
  s_[1] = x_dot + kTau * x_acc;
  s_[2] = theta + kTau * theta_dot;
  s_[3] = theta_dot + kTau * theta_acc;
  ++steps_;
  observe(obs);

  const bool terminal = is_terminal(s_);
  double reward = 1.0;
  if (done_) {
    if (!warned_) {
      spdlog::warn("cartpole_continuous: step() called after the episode terminated; reward is 0");
      warned_ = true;
    }
    reward = 0.0;
  }
  done_ = done_ || terminal;
  return {reward, terminal, false};
}

void CartPoleContinuous::observe(double* obs) const { std::copy(s_, s_ + 4, obs); }

void CartPoleContinuous::set_state(const std::vector<double>& s) {
  check_state(spec_.name, s, 4);
  std::copy(s.begin(), s.end(), s_);
  done_ = false;
  warned_ = false;
}

torch::Tensor CartPoleContinuous::terminated(const torch::Tensor& next_obs) const {
  const auto x = next_obs.select(1, 0);
  const auto th = next_obs.select(1, 2);
  return (x < -kXThreshold) | (x > kXThreshold) | (th < -kThetaThreshold) | (th > kThetaThreshold);
}

torch::Tensor CartPoleContinuous::reward(const torch::Tensor& obs, const torch::Tensor&, const torch::Tensor&) const {
  // +1 for every step taken from a live state, including the terminating one.
  return (~terminated(obs)).to(obs.scalar_type());
}

void CartPoleContinuous::snapshot(ByteWriter& out) const {
  out.put(s_);
  out.put(static_cast<uint8_t>(done_));
  out.put(static_cast<uint8_t>(warned_));
  out.put(steps_);
  out.put(rng_);
}

void CartPoleContinuous::restore(ByteReader& in) {
  double s[4];
  in.get_raw(s, sizeof s);
  check_state(spec_.name, std::vector<double>(s, s + 4), 4);
  done_ = in.get<uint8_t>() != 0;
  warned_ = in.get<uint8_t>() != 0;
  steps_ = in.get<int>();
  in.get(rng_);
  std::copy(s, s + 4, s_);
}

}  // namespace cdm::envs
