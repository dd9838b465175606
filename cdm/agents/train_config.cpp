#include "cdm/agents/train_config.h"

#include <fmt/format.h>

#include "cdm/core/error.h"

namespace cdm::agents {

void ScheduleConfig::visit(config::Visitor& v) {
  v.field("warmup_steps", warmup_steps, "env steps with uniformly random actions before learning starts",
          config::at_least(0));
  v.field("iteration_steps", iteration_steps, "env steps collected per iteration", config::at_least(1));
  v.field("updates_per_step", updates_per_step, "SAC updates after each collected env step", config::closed(0, 1000));
  v.field("model_updates", model_updates, "ensemble gradient steps per iteration", config::closed(0, 1000000));
  v.field("metric_updates", metric_updates, "metric gradient steps per iteration", config::closed(0, 1000000));
  v.field("policy_updates", policy_updates, "SAC updates at the end of each iteration", config::closed(0, 1000000));
  v.field("batch_size", batch_size, "minibatch size of the ensemble and metric updates", config::closed(2, 1 << 20));
  v.field("rollout_batch", rollout_batch, "start states of the model rollouts per iteration",
          config::closed(0, 10000000));
  v.field("rollout_horizon", rollout_horizon, "steps H of each model rollout", config::closed(1, 1000));
  v.field("model_retain_iterations", model_retain_iterations, "iterations of model rollouts kept",
          config::closed(1, 1000));
  v.field("real_ratio", real_ratio, "fraction of real transitions in each SAC batch of a model-based run",
          config::closed(0, 1));
  v.field("stability_batch", stability_batch, "states per evaluation of the policy's stability term",
          config::closed(1, 1 << 20));
  v.field("stability_every", stability_every,
          "the policy's stability term joins every k-th SAC update (1 = every update)", config::closed(1, 1000000));
  v.field("eval_every", eval_every, "iterations between evaluations", config::closed(1, 1000000));
  v.field("eval_episodes", eval_episodes, "episodes of the deterministic policy per evaluation",
          config::closed(1, 100000));
  v.field("checkpoint_every", checkpoint_every, "evaluations between checkpoints", config::closed(1, 1000000));
  v.field("replay_capacity", replay_capacity, "real transitions kept in the replay buffer",
          config::closed(1, 100000000));
}

TrainConfig::TrainConfig() {
  // Appendix C.2: learning rate 1e-3 and gradient-norm clip 1.0 for every network.
  sac.lr = 1e-3;
  sac.grad_clip = 1.0;
}

void TrainConfig::visit(config::Visitor& v) {
  v.field("algo", algo, "algorithm: cdm (Algorithm 1) or sac (model-free SAC on real data)", {"cdm", "sac"});
  v.field("steps", steps, "env steps of the run, warm-up included", config::at_least(1));
  v.field("seed", seed, "seed of every random source", config::at_least(0));
  v.field("device", device, "auto | cpu | cuda[:N]", {});
  v.field("threads", threads, "LibTorch intra-op threads", config::closed(1, 256));
  v.section("env", env, "environment");
  v.section("schedule", schedule, "data collection and update schedule");
  v.section("sac", sac, "SAC learner of the policy and critics");
  v.section("model", model, "dynamics ensemble");
  v.section("model_optim", model_optim, "optimiser of the dynamics ensemble");
  v.section("metric", metric, "contraction metric");
  v.section("metric_optim", metric_optim, "optimiser of the contraction metric");
  v.section("contraction", contraction, "contraction loss");
  v.section("displacement", displacement, "virtual displacements");
  v.section("stability", stability, "stability term of the policy and its adaptive weight");
}

void TrainConfig::validate() const {
  if (schedule.real_ratio < 1.0 && algo == "cdm" && schedule.rollout_batch == 0) {
    throw ConfigError("schedule.rollout_batch is 0 but schedule.real_ratio < 1 asks for model rollouts");
  }
}

}  // namespace cdm::agents
