#pragma once
// HalfCheetah (Gymnasium HalfCheetah-v4; v5 behaves identically): a planar runner.
// Model envs/assets/half_cheetah.xml (Euler, timestep 0.01), frame_skip 5 (dt
// 0.05 s), actions (−1, 1)⁶ on bthigh, bshin, bfoot, fthigh, fshin, ffoot; 1000 steps
// per episode; never terminates.
//
// Observation (17): qpos[1:9] (rootz, rooty, six hinge angles), qvel[0:9].
// Reward: (x_after − x_before)/dt − 0.1·Σa², x = qpos[0] (rootx), raw action.
// Reset: qpos = qpos0 + U(±0.1), qvel = 0.1·N(0, 1), all nine entries each;
// EnvOptions::reset_noise scales both widths.
//
// Batched reward (model rollouts): the observation has no rootx position, so the
// forward term is recovered through the centre of mass (envs/planar_com.h): rootx
// moves by Δcom_x − Δoffset, where the offset of the centre of mass from the root
// is a function of the observed angles (exact), and Δcom_x integrates the
// centre-of-mass velocity, which joint torques do not change (only contacts and
// gravity do). MuJoCo's Euler step advances positions with the new velocity,
// Δcom_x = timestep·(v₁ + … + v₅); with the velocity interpolated linearly between
// the observed v₀ (obs) and v₅ (next_obs) this is dt·(0.4·v₀ + 0.6·v₅). The
// estimate is exact for a constant centre-of-mass acceleration over the step (in
// the air, or while sliding at constant friction); contact impulses within a step
// make it approximate. tests/envs/half_cheetah_test.cpp measures its error against
// step() on random-action trajectories. The control term is exact.

#include "envs/mujoco_env.h"
#include "envs/planar_com.h"

namespace cdm::envs {

class HalfCheetah : public MujocoEnv {
 public:
  static constexpr int kFrameSkip = 5;
  static constexpr int kMaxEpisodeSteps = 1000;
  static constexpr double kForwardWeight = 1.0;  // weight of the x velocity (m/s)
  static constexpr double kControlWeight = 0.1;  // weight of Σa²
  static constexpr double kResetNoise = 0.1;     // qpos half-width and qvel standard deviation
  // Weight of the pre-step centre-of-mass velocity in the batched forward estimate
  // (the post-step velocity gets 1 − this).
  static constexpr double kPreVelocityWeight = 0.4;

  // The terms of the last step's reward (Gymnasium's info).
  struct Info {
    double x_position = 0.0;      // rootx after the step (m)
    double x_velocity = 0.0;      // (x_after − x_before)/dt (m/s)
    double reward_forward = 0.0;  // kForwardWeight · x_velocity
    double reward_ctrl = 0.0;     // −kControlWeight · Σa²
  };

  explicit HalfCheetah(const EnvOptions& options = {});

  StepInfo step_into(const double* action, double* obs) override;
  void observe(double* obs) const override;
  torch::Tensor reward(const torch::Tensor& obs, const torch::Tensor& act,
                       const torch::Tensor& next_obs) const override;
  torch::Tensor terminated(const torch::Tensor& next_obs) const override;

  const Info& last_info() const { return info_; }
  // Safety-Gymnasium's velocity task (SafetyXVelocity-v1): the forward velocity above 3.2096 m/s.
  ConstraintSpec constraint() const override { return {"forward velocity (m/s)", 3.2096}; }
  double constraint_value() const override { return info_.x_velocity; }

 private:
  void reset_model() override;
  // Centre-of-mass offset and rate of observations [B, 17].
  std::pair<torch::Tensor, torch::Tensor> com_offset(const torch::Tensor& obs) const;

  PlanarCom com_;
  std::vector<int64_t> angle_cols_;  // observation columns of the hinge angles
  std::vector<int64_t> rate_cols_;   // observation columns of the hinge rates
  Info info_;
};

}  // namespace cdm::envs
