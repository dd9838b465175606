#include "envs/walker2d.h"

#include <algorithm>

#include <torch/torch.h>

namespace cdm::envs {

Walker2d::Walker2d(const EnvOptions& options)
    : MujocoEnv(embedded_model(options.version == 5 ? "walker2d_v5" : "walker2d"), "walker2d", kFrameSkip, 17,
                kMaxEpisodeSteps, options) {}

bool Walker2d::is_healthy(double z, double angle) {
  return kHealthyZMin < z && z < kHealthyZMax && kHealthyAngleMin < angle && angle < kHealthyAngleMax;
}

StepInfo Walker2d::step_into(const double* action, double* obs) {
  const double x_before = data()->qpos[0];
  do_simulation(action);
  const double* qpos = data()->qpos;
  const double x_after = qpos[0];
  info_.x_position = x_after;
  info_.x_velocity = (x_after - x_before) / spec_.dt;
  const double ctrl_cost = kControlWeight * sum_squares(action, spec_.act_dim);
  info_.reward_forward = kForwardWeight * info_.x_velocity;
  const bool healthy = is_healthy(qpos[1], qpos[2]);
  // v4 (terminate_when_unhealthy): paid whenever healthy or terminating, i.e. always.
  info_.reward_survive = (version() == 4 || healthy) ? kHealthyReward : 0.0;
  info_.reward_ctrl = -ctrl_cost;
  ++steps_;
  observe(obs);
  return {(info_.reward_forward + info_.reward_survive) - ctrl_cost, !healthy, false};
}

void Walker2d::observe(double* obs) const {
  const mjData* d = data();
  for (int i = 1; i < 9; ++i) obs[i - 1] = d->qpos[i];
  for (int i = 0; i < 9; ++i) obs[8 + i] = std::clamp(d->qvel[i], -kVelocityClip, kVelocityClip);
}

void Walker2d::reset_model() {
  mjData* d = mutable_data();
  const double s = kResetNoise * reset_noise();
  for (int i = 0; i < 9; ++i) d->qpos[i] += rng().uniform(-s, s);
  for (int i = 0; i < 9; ++i) d->qvel[i] += rng().uniform(-s, s);
}

torch::Tensor Walker2d::healthy(const torch::Tensor& obs) {
  const auto z = obs.select(1, 0), angle = obs.select(1, 1);
  return (z > kHealthyZMin) & (z < kHealthyZMax) & (angle > kHealthyAngleMin) & (angle < kHealthyAngleMax);
}

torch::Tensor Walker2d::reward(const torch::Tensor& obs, const torch::Tensor& act,
                               const torch::Tensor& next_obs) const {
  const auto x_velocity = 0.5 * (obs.select(1, 8) + next_obs.select(1, 8));
  const auto reward_forward = kForwardWeight * x_velocity;
  torch::Tensor reward_survive;
  if (version() == 4) {
    reward_survive = torch::full({next_obs.size(0)}, kHealthyReward, next_obs.options());
  } else {
    reward_survive = healthy(next_obs).to(next_obs.scalar_type()) * kHealthyReward;
  }
  return (reward_forward + reward_survive) - kControlWeight * sum_squares(act);
}

torch::Tensor Walker2d::terminated(const torch::Tensor& next_obs) const { return ~healthy(next_obs); }

}  // namespace cdm::envs
