#pragma once
// A small, fast training config for tests of the algorithms and the run directory.

#include <string>

#include "cdm/agents/cdm_agent.h"
#include "baselines/cpo/cpo.h"
#include "baselines/learned_ccm/learned_ccm.h"
#include "baselines/mbpo/mbpo.h"
#include "baselines/pets/pets.h"
#include "baselines/ppo/ppo.h"
#include "baselines/td3/td3.h"
#include "cdm/agents/sac_agent.h"
#include "experiments/algorithms.h"

namespace cdm::test {

inline agents::RunConfig tiny_config(const std::string& env = "pendulum", const std::string& algo = "cdm") {
  auto c = experiments::make_run_config(algo);
  c.env.name = env;
  c.steps = 600;
  c.device = "cpu";
  c.eval.every = 1;
  c.eval.episodes = 1;
  auto off_policy = [](agents::OffPolicySchedule& s) {
    s.warmup_steps = 300;
    s.iteration_steps = 100;
    s.updates_per_step = 1;
  };
  if (algo == "cdm") {
    auto& a = c.settings<agents::CdmSettings>();
    off_policy(a.schedule);
    a.schedule.model_updates = 5;
    a.schedule.metric_updates = 5;
    a.schedule.batch_size = 64;
    a.schedule.rollout_batch = 100;
    a.schedule.stability_batch = 16;
    a.sac.hidden_width = 32;
    a.sac.batch_size = 64;
    a.model.hidden = 32;
    a.model.members = 3;
    a.metric.hidden = 16;
  } else if (algo == "sac") {
    auto& a = c.settings<agents::SacSettings>();
    off_policy(a.schedule);
    a.sac.hidden_width = 32;
    a.sac.batch_size = 64;
  } else if (algo == "mbpo") {
    auto& a = c.settings<baselines::MbpoSettings>();
    off_policy(a.schedule);
    a.schedule.rollout_batch = 100;
    a.sac.hidden_width = 32;
    a.sac.batch_size = 64;
    a.model.members = 3;
    a.model.elites = 2;
    a.model.hidden = 16;
    a.model.layers = 2;
    a.model_train.batch_size = 64;
    a.model_train.max_epochs = 2;
  } else if (algo == "pets") {
    auto& a = c.settings<baselines::PetsSettings>();
    a.schedule.warmup_steps = 300;
    a.schedule.train_every = 100;
    a.planner.horizon = 5;
    a.planner.population = 20;
    a.planner.elite_ratio = 0.2;
    a.planner.iterations = 2;
    a.planner.particles = 2;
    a.model.members = 3;
    a.model.elites = 2;
    a.model.hidden = 16;
    a.model.layers = 2;
    a.model_train.batch_size = 64;
    a.model_train.max_epochs = 2;
  } else if (algo == "td3") {
    auto& a = c.settings<baselines::Td3Settings>();
    off_policy(a.schedule);
    a.td3.hidden_width = 32;
    a.td3.batch_size = 64;
  } else if (algo == "ppo") {
    auto& a = c.settings<baselines::PpoSettings>();
    a.schedule.rollout_steps = 100;
    a.schedule.num_envs = 2;
    a.ppo.hidden_width = 16;
    a.ppo.minibatches = 4;
    a.ppo.epochs = 2;
  } else if (algo == "cpo") {
    c.env.cost = true;
    auto& a = c.settings<baselines::CpoSettings>();
    a.schedule.rollout_steps = 100;
    a.schedule.num_envs = 2;
    a.cpo.hidden_width = 16;
    a.cpo.value_epochs = 2;
    a.cpo.value_minibatches = 4;
    a.cpo.cost_limit = 5;
  } else if (algo == "learned_ccm") {
    auto& a = c.settings<baselines::LearnedCcmSettings>();
    off_policy(a.schedule);
    a.schedule.model_updates = 5;
    a.schedule.metric_updates = 5;
    a.schedule.batch_size = 64;
    a.schedule.rollout_batch = 100;
    a.schedule.stability_batch = 16;
    a.sac.hidden_width = 32;
    a.sac.batch_size = 64;
    a.model.hidden = 32;
    a.model.members = 3;
    a.metric.hidden = 16;
  }
  return c;
}

}  // namespace cdm::test
