#include "envs/reacher.h"

#include <cmath>

#include <torch/torch.h>

namespace cdm::envs {

Reacher::Reacher(const EnvOptions& options)
    : MujocoEnv(embedded_model("reacher"), "reacher", kFrameSkip, options.version == 5 ? 10 : 11,
                kMaxEpisodeSteps, options),
      fingertip_(body_id("fingertip")),
      target_(body_id("target")) {}

void Reacher::tip_to_target(double* out) const {
  const double* x = data()->xpos;
  for (int k = 0; k < 3; ++k) out[k] = x[3 * fingertip_ + k] - x[3 * target_ + k];
}

namespace {
double norm3(const double* v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }
}  // namespace

StepInfo Reacher::step_into(const double* action, double* obs) {
  double vec[3];
  if (version() == 4) tip_to_target(vec);
  do_simulation(action);
  if (version() != 4) tip_to_target(vec);
  info_.reward_dist = -kDistanceWeight * norm3(vec);
  info_.reward_ctrl = -kControlWeight * sum_squares(action, spec_.act_dim);
  ++steps_;
  observe(obs);
  return {info_.reward_dist + info_.reward_ctrl, false, false};
}

double Reacher::constraint_value() const {
  const double* qvel = data()->qvel;
  return std::hypot(qvel[0], qvel[1]);
}

void Reacher::observe(double* obs) const {
  const double* qpos = data()->qpos;
  const double* qvel = data()->qvel;
  obs[0] = std::cos(qpos[0]);
  obs[1] = std::cos(qpos[1]);
  obs[2] = std::sin(qpos[0]);
  obs[3] = std::sin(qpos[1]);
  obs[4] = qpos[2];
  obs[5] = qpos[3];
  obs[6] = qvel[0];
  obs[7] = qvel[1];
  double vec[3];
  tip_to_target(vec);
  obs[8] = vec[0];
  obs[9] = vec[1];
  if (version() == 4) obs[10] = vec[2];
}

void Reacher::reset_model() {
  mjData* d = mutable_data();
  const double s = reset_noise();
  // Four angle draws (Gymnasium draws nq values and then overwrites the target's).
  for (int i = 0; i < 4; ++i) d->qpos[i] += s * rng().uniform(-kArmNoise, kArmNoise);
  double gx = 0, gy = 0;
  do {
    gx = rng().uniform(-kGoalRadius, kGoalRadius);
    gy = rng().uniform(-kGoalRadius, kGoalRadius);
  } while (!(std::sqrt(gx * gx + gy * gy) < kGoalRadius));
  d->qpos[2] = gx;
  d->qpos[3] = gy;
  for (int i = 0; i < 4; ++i) d->qvel[i] += s * rng().uniform(-kArmVelNoise, kArmVelNoise);
  d->qvel[2] = 0.0;
  d->qvel[3] = 0.0;
}

torch::Tensor Reacher::reward(const torch::Tensor& obs, const torch::Tensor& act,
                              const torch::Tensor& next_obs) const {
  const auto& o = version() == 4 ? obs : next_obs;
  const auto dx = o.select(1, 8), dy = o.select(1, 9);
  auto sq = dx * dx + dy * dy;
  if (version() == 4) {
    const auto dz = o.select(1, 10);
    sq = sq + dz * dz;
  }
  const auto reward_dist = -kDistanceWeight * sq.sqrt();
  const auto reward_ctrl = -kControlWeight * sum_squares(act);
  return reward_dist + reward_ctrl;
}

torch::Tensor Reacher::terminated(const torch::Tensor& next_obs) const {
  return torch::zeros({next_obs.size(0)}, next_obs.options().dtype(torch::kBool));
}

}  // namespace cdm::envs
