#pragma once
// Pendulum-v1 (Gymnasium), exactly: g = 10, dt = 0.05, semi-implicit Euler,
// cost from the pre-update state with the clipped torque. State (θ, θ̇),
// θ = 0 upright; observation (cos θ, sin θ, θ̇).

#include <cmath>

#include "cdm/core/random.h"
#include "envs/env.h"

namespace cdm::envs {

class Pendulum : public Env {
 public:
  static constexpr double kGravity = 10.0;
  static constexpr double kMass = 1.0;
  static constexpr double kLength = 1.0;
  static constexpr double kDt = 0.05;
  static constexpr double kMaxSpeed = 8.0;
  static constexpr double kMaxTorque = 2.0;

  explicit Pendulum(const EnvOptions& options = {});

  const EnvSpec& spec() const override { return spec_; }
  void seed(uint64_t s) override { rng_.seed_with(s); }
  void reset_into(double* obs) override;
  StepInfo step_into(const double* action, double* obs) override;
  void observe(double* obs) const override;
  std::vector<double> state() const override { return {theta_, theta_dot_}; }
  void set_state(const std::vector<double>& s) override;
  torch::Tensor reward(const torch::Tensor& obs, const torch::Tensor& act,
                       const torch::Tensor& next_obs) const override;
  torch::Tensor terminated(const torch::Tensor& next_obs) const override;
  int elapsed_steps() const override { return steps_; }
  void snapshot(ByteWriter& out) const override;
  void restore(ByteReader& in) override;
  // |θ̇| above 4 rad/s: a swing-up from rest needs ≈ 4.7 rad/s at the bottom even under full torque
  // all the way up, so every swing-up pays a few steps and a fast one many.
  ConstraintSpec constraint() const override { return {"|θ̇| (rad/s)", 4.0}; }
  double constraint_value() const override { return std::abs(theta_dot_); }

  // ((x + π) mod 2π) − π with floor-mod, as Gymnasium's angle_normalize.
  static double angle_normalize(double x);

 private:
  EnvSpec spec_;
  double reset_noise_;
  Rng rng_;
  double theta_ = 0.0, theta_dot_ = 0.0;
  int steps_ = 0;
};

}  // namespace cdm::envs
