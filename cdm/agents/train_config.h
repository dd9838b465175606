#pragma once
// The complete configuration of a training run (every knob of Algorithm 1), as config sections.

#include <cstdint>
#include <string>

#include "cdm/agents/sac.h"
#include "cdm/contraction/displacement.h"
#include "cdm/contraction/losses.h"
#include "cdm/contraction/stability.h"
#include "cdm/core/config.h"
#include "cdm/models/contraction_metric.h"
#include "cdm/models/dynamics_ensemble.h"
#include "cdm/models/ensemble_trainer.h"
#include "envs/env.h"

namespace cdm::agents {

// When data is collected and which updates run (config section `schedule`).
//
// One iteration collects `iteration_steps` env steps with the policy, running
// `updates_per_step` SAC updates after each step, then trains the ensemble (`model_updates`),
// the metric (`metric_updates`), refreshes the model-rollout buffer and runs `policy_updates`
// further SAC updates. The `paper` preset (Appendix C.2) uses 10 episodes per iteration with
// 50/25/50 updates; the `efficient` preset trains the model every few hundred steps and runs
// SAC updates after every env step on model rollouts, as MBPO schedules it.
struct ScheduleConfig : config::Section {
  int64_t warmup_steps = 1000;        // uniformly random actions before learning starts
  int64_t iteration_steps = 250;      // env steps collected per iteration
  int updates_per_step = 10;          // SAC updates after each collected env step
  int model_updates = 200;            // ensemble gradient steps per iteration
  int metric_updates = 50;            // metric gradient steps per iteration
  int policy_updates = 0;             // SAC updates at the end of each iteration
  int batch_size = 256;               // minibatch of the ensemble and metric updates
  int rollout_batch = 2000;           // start states of the model rollouts per iteration
  int rollout_horizon = 5;            // H, steps of each model rollout
  int model_retain_iterations = 5;    // iterations of rollouts kept in the model buffer
  double real_ratio = 0.1;            // fraction of real transitions in each SAC batch
  int stability_batch = 64;           // states per evaluation of the policy's stability term
  int stability_every = 1;            // the stability term joins every k-th SAC update
  int eval_every = 1;                 // iterations between evaluations
  int eval_episodes = 10;             // episodes of the deterministic policy per evaluation
  int checkpoint_every = 1;           // evaluations between checkpoints (and one at the end)
  int64_t replay_capacity = 1000000;  // real transitions kept
  void visit(config::Visitor& v) override;
};

// The whole run.
struct TrainConfig : config::Section {
  std::string algo = "cdm";        // cdm | sac (model-free SAC on real data)
  int64_t steps = 15000;           // env steps of the run (warm-up included)
  int64_t seed = 0;                // seed of every random source
  std::string device = "auto";     // auto | cpu | cuda[:N]
  int threads = 1;                 // LibTorch intra-op threads
  envs::EnvOptions env;
  ScheduleConfig schedule;
  SacConfig sac;
  models::DynamicsEnsembleConfig model;
  models::OptimizerConfig model_optim;
  models::ContractionMetricConfig metric;
  models::OptimizerConfig metric_optim;
  contraction::ContractionLossConfig contraction;
  contraction::DisplacementConfig displacement;
  contraction::StabilityConfig stability;

  TrainConfig();
  void visit(config::Visitor& v) override;
  void validate() const override;
};

}  // namespace cdm::agents
