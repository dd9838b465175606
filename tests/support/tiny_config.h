#pragma once
// A small, fast training config for tests of the agent and the run directory.

#include "cdm/agents/train_config.h"

namespace cdm::test {

inline agents::TrainConfig tiny_config(const std::string& env = "pendulum", const std::string& algo = "cdm") {
  agents::TrainConfig c;
  c.env.name = env;
  c.algo = algo;
  c.steps = 600;
  c.device = "cpu";
  auto& s = c.schedule;
  s.warmup_steps = 300;
  s.iteration_steps = 100;
  s.updates_per_step = 1;
  s.model_updates = 5;
  s.metric_updates = 5;
  s.batch_size = 64;
  s.rollout_batch = 100;
  s.eval_every = 1;
  s.eval_episodes = 1;
  s.stability_batch = 16;
  c.sac.hidden_width = 32;
  c.sac.batch_size = 64;
  c.model.hidden = 32;
  c.model.members = 3;
  c.metric.hidden = 16;
  return c;
}

}  // namespace cdm::test
