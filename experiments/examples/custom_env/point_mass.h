#pragma once
// A task of the user's own: a point mass on a line, pushed by a bounded force towards the origin.
//
// State and observation (x, v); action a ∈ [−1, 1]; semi-implicit Euler with dt = 0.05:
// v' = v + dt·a, x' = x + dt·v'. Reward −(x² + 0.1·v² + 0.001·a²) of the state before the step.
// The episode terminates when |x'| > 4 and is cut after 100 steps. Reset: x ~ U(−2, 2),
// v ~ U(−0.5, 0.5) (scaled by env.reset_noise).
//
// Model-based algorithms score model rollouts with reward() and terminated(), which must agree
// with step_into(); they are written on batches of tensors. Checkpoints hold the environment
// mid-episode through snapshot() and restore(): everything that decides its next steps.

#include "cdm/core/random.h"
#include "envs/env.h"

class PointMass : public cdm::envs::Env {
 public:
  explicit PointMass(const cdm::envs::EnvOptions& options);

  const cdm::envs::EnvSpec& spec() const override { return spec_; }
  void seed(uint64_t seed) override { rng_ = cdm::Rng(seed); }
  void reset_into(double* obs) override;
  cdm::envs::StepInfo step_into(const double* action, double* obs) override;
  void observe(double* obs) const override;
  std::vector<double> state() const override { return {x_, v_}; }
  void set_state(const std::vector<double>& s) override;
  torch::Tensor reward(const torch::Tensor& obs, const torch::Tensor& act,
                       const torch::Tensor& next_obs) const override;
  torch::Tensor terminated(const torch::Tensor& next_obs) const override;
  int elapsed_steps() const override { return steps_; }
  void snapshot(cdm::ByteWriter& out) const override;
  void restore(cdm::ByteReader& in) override;

 private:
  cdm::envs::EnvSpec spec_;
  double reset_noise_;
  cdm::Rng rng_{0};
  double x_ = 0.0, v_ = 0.0;
  int steps_ = 0;
};
