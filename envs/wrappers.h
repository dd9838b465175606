#pragma once
// Environment wrappers: time limit, action rescaling, the constraint's cost signal and observation noise.

#include <memory>

#include "cdm/core/random.h"
#include "envs/env.h"

namespace cdm::envs {

// Truncates episodes after `max_steps` steps (truncated, not terminated).
class TimeLimit : public EnvWrapper {
 public:
  TimeLimit(std::unique_ptr<Env> inner, int max_steps);
  const EnvSpec& spec() const override { return spec_; }
  void reset_into(double* obs) override;
  StepInfo step_into(const double* action, double* obs) override;
  int elapsed_steps() const override { return steps_; }
  void snapshot(ByteWriter& out) const override;
  void restore(ByteReader& in) override;
  using Env::reset;
  using Env::step;

 private:
  EnvSpec spec_;
  int max_steps_;
  int steps_ = 0;
};

// Exposes actions in [−1, 1] and maps them affinely onto the inner bounds.
class RescaleAction : public EnvWrapper {
 public:
  explicit RescaleAction(std::unique_ptr<Env> inner);
  const EnvSpec& spec() const override { return spec_; }
  StepInfo step_into(const double* action, double* obs) override;
  torch::Tensor reward(const torch::Tensor& obs, const torch::Tensor& act,
                       const torch::Tensor& next_obs) const override;
  using Env::reset;
  using Env::step;

  // Maps a [−1, 1] action tensor [B, act_dim] onto the inner bounds.
  torch::Tensor to_native(const torch::Tensor& act) const;

 private:
  EnvSpec spec_;
  std::vector<double> scale_, offset_;
  std::vector<double> buf_;
};

// Sets StepInfo::cost to 1 when the inner environment's constraint_value() after the step exceeds
// `threshold`, else 0.
class CostSignal : public EnvWrapper {
 public:
  CostSignal(std::unique_ptr<Env> inner, double threshold);
  StepInfo step_into(const double* action, double* obs) override;
  double threshold() const { return threshold_; }
  using Env::reset;
  using Env::step;

 private:
  double threshold_;
};

// Adds N(0, std_i²) to dimension i of every observation (reset, step, observe), drawn from a
// stream of its own seeded through seed(); the physical state, rewards and terminations are the
// inner environment's. Its stream is not part of snapshot(): observation noise is set for evaluations
// only (`cdm eval --obs-noise`, a fresh environment), so that a checkpoint of a training run loads
// into the evaluation's algorithm with or without it.
class ObservationNoise : public EnvWrapper {
 public:
  ObservationNoise(std::unique_ptr<Env> inner, std::vector<double> std);
  void seed(uint64_t s) override;
  void reset_into(double* obs) override;
  StepInfo step_into(const double* action, double* obs) override;
  void observe(double* obs) const override;
  using Env::reset;
  using Env::step;

 private:
  void perturb(double* obs) const;
  std::vector<double> std_;
  mutable Rng rng_;
};

}  // namespace cdm::envs
