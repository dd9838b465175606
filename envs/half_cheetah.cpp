#include "envs/half_cheetah.h"

#include <torch/torch.h>

namespace cdm::envs {

HalfCheetah::HalfCheetah(const EnvOptions& options)
    : MujocoEnv(embedded_model("half_cheetah"), "half_cheetah", kFrameSkip, 17, kMaxEpisodeSteps, options),
      com_(model()) {
  // Observation = qpos[1:9] then qvel[0:9].
  for (int q : com_.hinge_qpos()) angle_cols_.push_back(q - 1);
  for (int v : com_.hinge_dof()) rate_cols_.push_back(8 + v);
}

StepInfo HalfCheetah::step_into(const double* action, double* obs) {
  const double x_before = data()->qpos[0];
  do_simulation(action);
  const double x_after = data()->qpos[0];
  info_.x_position = x_after;
  info_.x_velocity = (x_after - x_before) / spec_.dt;
  const double ctrl_cost = kControlWeight * sum_squares(action, spec_.act_dim);
  info_.reward_forward = kForwardWeight * info_.x_velocity;
  info_.reward_ctrl = -ctrl_cost;
  ++steps_;
  observe(obs);
  return {info_.reward_forward - ctrl_cost, false, false};
}

void HalfCheetah::observe(double* obs) const {
  const mjData* d = data();
  for (int i = 1; i < 9; ++i) obs[i - 1] = d->qpos[i];
  for (int i = 0; i < 9; ++i) obs[8 + i] = d->qvel[i];
}

void HalfCheetah::reset_model() {
  mjData* d = mutable_data();
  const double s = kResetNoise * reset_noise();
  for (int i = 0; i < 9; ++i) d->qpos[i] += rng().uniform(-s, s);
  for (int i = 0; i < 9; ++i) d->qvel[i] += s * rng().normal();
}

std::pair<torch::Tensor, torch::Tensor> HalfCheetah::com_offset(const torch::Tensor& obs) const {
  const auto long_opts = torch::TensorOptions().dtype(torch::kLong);
  const auto angles = obs.index_select(1, torch::tensor(angle_cols_, long_opts).to(obs.device()));
  const auto rates = obs.index_select(1, torch::tensor(rate_cols_, long_opts).to(obs.device()));
  return com_.offset(angles, rates);
}

torch::Tensor HalfCheetah::reward(const torch::Tensor& obs, const torch::Tensor& act,
                                  const torch::Tensor& next_obs) const {
  const auto [off0, rate0] = com_offset(obs);
  const auto [off1, rate1] = com_offset(next_obs);
  const auto com_v0 = obs.select(1, 8) + rate0, com_v1 = next_obs.select(1, 8) + rate1;
  const auto com_progress = kPreVelocityWeight * com_v0 + (1.0 - kPreVelocityWeight) * com_v1;
  const auto x_velocity = com_progress - (off1 - off0) / spec_.dt;
  return kForwardWeight * x_velocity - kControlWeight * sum_squares(act);
}

torch::Tensor HalfCheetah::terminated(const torch::Tensor& next_obs) const {
  return torch::zeros({next_obs.size(0)}, next_obs.options().dtype(torch::kBool));
}

}  // namespace cdm::envs
