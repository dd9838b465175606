#pragma once
// Reacher (Gymnasium Reacher-v4 by default, Reacher-v5 with version 5): a two-link
// planar arm moves its fingertip to a target. Model envs/assets/reacher.xml (RK4,
// timestep 0.01), frame_skip 2 (dt 0.02 s), actions (−1, 1)² on the two motors
// (gear 200), 50 steps per episode, never terminates.
//
// Observation (v4, 11 values): cos q0, cos q1, sin q0, sin q1, target x, target y
// (qpos[2:4]), q̇0, q̇1, fingertip − target (x, y, z; z is always 0). v5 drops the z
// component (10 values). Positions are body-frame xpos as the last mj_step left them.
//
// Reward: −‖fingertip − target‖ − Σa² with the raw action. v4 measures the distance
// before the physics step, v5 after it.
//
// Reset: arm angles U(±0.1), target uniform in the disk of radius 0.2 (rejection
// from U(±0.2)²), arm velocities U(±0.005), target velocity 0. EnvOptions::reset_noise
// scales the arm's widths; the target is sampled at every scale.
//
// The batched reward is exact: the distance vector is part of the observation
// before (v4) or after (v5) the step.

#include "envs/mujoco_env.h"

namespace cdm::envs {

class Reacher : public MujocoEnv {
 public:
  static constexpr int kFrameSkip = 2;
  static constexpr int kMaxEpisodeSteps = 50;
  static constexpr double kDistanceWeight = 1.0;  // weight of the distance term
  static constexpr double kControlWeight = 1.0;   // weight of Σa²
  static constexpr double kArmNoise = 0.1;        // half-width of the arm angles' reset (rad)
  static constexpr double kArmVelNoise = 0.005;   // half-width of the arm velocities' reset (rad/s)
  static constexpr double kGoalRadius = 0.2;      // radius of the target's reset disk (m)

  // The terms of the last step's reward (Gymnasium's info).
  struct Info {
    double reward_dist = 0.0;  // −weight · distance
    double reward_ctrl = 0.0;  // −weight · Σa²
  };

  explicit Reacher(const EnvOptions& options = {});

  StepInfo step_into(const double* action, double* obs) override;
  void observe(double* obs) const override;
  torch::Tensor reward(const torch::Tensor& obs, const torch::Tensor& act,
                       const torch::Tensor& next_obs) const override;
  torch::Tensor terminated(const torch::Tensor& next_obs) const override;

  const Info& last_info() const { return info_; }
  // The arm's joint speed ‖(q̇_shoulder, q̇_elbow)‖ above 5 rad/s: reach without whipping the arm.
  ConstraintSpec constraint() const override { return {"joint speed (rad/s)", 5.0}; }
  double constraint_value() const override;
  // fingertip xpos − target xpos (3 values).
  void tip_to_target(double* out) const;

 private:
  void reset_model() override;

  int fingertip_;
  int target_;
  Info info_;
};

}  // namespace cdm::envs
