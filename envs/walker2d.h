#pragma once
// Walker2d (Gymnasium Walker2d-v4 by default, Walker2d-v5 with version 5): a planar
// biped walks forward. Models envs/assets/walker2d.xml (v4: right-foot friction 0.9)
// and walker2d_v5.xml (both feet 1.9); RK4, timestep 0.002, frame_skip 4 (dt
// 0.008 s), actions (−1, 1)⁶ on thigh, leg, foot, thigh_left, leg_left, foot_left;
// 1000 steps per episode.
//
// Observation (17): qpos[1:9] (torso height z, torso angle, six hinge angles) and
// clip(qvel, −10, 10) (the clip is in the observation only).
// Healthy: 0.8 < z < 2.0 and −1 < angle < 1 (strict), on the post-step qpos;
// terminated = not healthy.
// Reward: (x_after − x_before)/dt + healthy_reward − 0.001·Σa² (raw action). v4 pays
// healthy_reward = 1 on every step, the terminating one included; v5 pays it only
// while healthy.
// Reset: qpos = qpos0 + U(±0.005), qvel = U(±0.005), all nine entries each;
// EnvOptions::reset_noise scales both widths.
//
// Batched reward (model rollouts): the observation has no rootx position, so the
// forward term uses the observed x velocities: RK4 integrates the velocity over the
// step, (x_after − x_before)/dt ≈ (v₀ + v₁)/2 with v₀ from obs and v₁ from
// next_obs (trapezoid rule, exact for a velocity linear in time; off when the
// observation clip at ±10 m/s is active). The centre-of-mass route HalfCheetah takes
// (envs/planar_com.h) is not used: it needs every joint rate, and the clip at ±10
// rad/s binds often for the leg joints. tests/envs/walker2d_test.cpp measures the
// error against step() on random-action trajectories. The healthy and control terms
// and the termination are exact.

#include "envs/mujoco_env.h"

namespace cdm::envs {

class Walker2d : public MujocoEnv {
 public:
  static constexpr int kFrameSkip = 4;
  static constexpr int kMaxEpisodeSteps = 1000;
  static constexpr double kForwardWeight = 1.0;     // weight of the x velocity (m/s)
  static constexpr double kHealthyReward = 1.0;     // per-step survival reward
  static constexpr double kControlWeight = 1e-3;    // weight of Σa²
  static constexpr double kHealthyZMin = 0.8;       // torso height bounds (m), exclusive
  static constexpr double kHealthyZMax = 2.0;
  static constexpr double kHealthyAngleMin = -1.0;  // torso angle bounds (rad), exclusive
  static constexpr double kHealthyAngleMax = 1.0;
  static constexpr double kVelocityClip = 10.0;     // |qvel| bound in the observation
  static constexpr double kResetNoise = 5e-3;       // half-width of the qpos and qvel reset

  // The terms of the last step's reward (Gymnasium's info).
  struct Info {
    double x_position = 0.0;      // rootx after the step (m)
    double x_velocity = 0.0;      // (x_after − x_before)/dt (m/s)
    double reward_forward = 0.0;  // kForwardWeight · x_velocity
    double reward_survive = 0.0;  // healthy reward paid on this step
    double reward_ctrl = 0.0;     // −kControlWeight · Σa²
  };

  explicit Walker2d(const EnvOptions& options = {});

  StepInfo step_into(const double* action, double* obs) override;
  void observe(double* obs) const override;
  torch::Tensor reward(const torch::Tensor& obs, const torch::Tensor& act,
                       const torch::Tensor& next_obs) const override;
  torch::Tensor terminated(const torch::Tensor& next_obs) const override;

  const Info& last_info() const { return info_; }
  // Safety-Gymnasium's velocity task (SafetyXVelocity-v1): the forward velocity above 2.3415 m/s.
  ConstraintSpec constraint() const override { return {"forward velocity (m/s)", 2.3415}; }
  double constraint_value() const override { return info_.x_velocity; }
  // The healthy test on the torso height z = qpos[1] and angle = qpos[2].
  static bool is_healthy(double z, double angle);

 private:
  void reset_model() override;
  // Healthy mask of observations [B, 17] (z and angle are obs[0] and obs[1]).
  static torch::Tensor healthy(const torch::Tensor& obs);

  Info info_;
};

}  // namespace cdm::envs
