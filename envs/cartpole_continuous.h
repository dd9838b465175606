#pragma once
// Continuous CartPole (mbrl-lib's `cartpole_continuous`): force = 10·a with a
// clipped to [−1, 1], explicit Euler in Gymnasium's order, strict termination
// thresholds on the post-step state, +1 on every step including the
// terminating one, U(±0.05) reset, 200 steps. State = observation = (x, ẋ, θ, θ̇).

#include <cmath>

#include "cdm/core/random.h"
#include "envs/env.h"

namespace cdm::envs {

class CartPoleContinuous : public Env {
 public:
  static constexpr double kGravity = 9.8;
  static constexpr double kMassCart = 1.0;
  static constexpr double kMassPole = 0.1;
  static constexpr double kTotalMass = kMassCart + kMassPole;
  static constexpr double kHalfLength = 0.5;
  static constexpr double kPoleMassLength = kMassPole * kHalfLength;
  static constexpr double kForceMag = 10.0;
  static constexpr double kTau = 0.02;
  static constexpr double kXThreshold = 2.4;
  static constexpr double kThetaThreshold = 12.0 * 2.0 * M_PI / 360.0;

  explicit CartPoleContinuous(const EnvOptions& options = {});

  const EnvSpec& spec() const override { return spec_; }
  void seed(uint64_t s) override { rng_.seed_with(s); }
  void reset_into(double* obs) override;
  StepInfo step_into(const double* action, double* obs) override;
  void observe(double* obs) const override;
  std::vector<double> state() const override { return {s_[0], s_[1], s_[2], s_[3]}; }
  void set_state(const std::vector<double>& s) override;
  torch::Tensor reward(const torch::Tensor& obs, const torch::Tensor& act,
                       const torch::Tensor& next_obs) const override;
  torch::Tensor terminated(const torch::Tensor& next_obs) const override;
  int elapsed_steps() const override { return steps_; }
  void snapshot(ByteWriter& out) const override;
  void restore(ByteReader& in) override;
  // |x| above 1 m: the cart kept within the middle of its ±2.4 m track.
  ConstraintSpec constraint() const override { return {"|x| (m)", 1.0}; }
  double constraint_value() const override { return std::abs(s_[0]); }

  // Whether a state lies outside the strict thresholds.
  static bool is_terminal(const double* s);

 private:
  EnvSpec spec_;
  double reset_noise_;
  Rng rng_;
  double s_[4] = {0, 0, 0, 0};
  bool done_ = false;        // a terminating step has happened
  bool warned_ = false;      // the step-after-termination warning was logged
  int steps_ = 0;
};

}  // namespace cdm::envs
