// The presets that claim a published reference hold that reference's numbers. Each expectation
// names the file and key it comes from (docs/algorithms.md has the same table); a preset edited away
// from its reference fails here.

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "baselines/cpo/cpo.h"
#include "baselines/mbpo/mbpo.h"
#include "baselines/pets/pets.h"
#include "cdm/agents/sac_agent.h"
#include "experiments/algorithms.h"
#include "experiments/presets.h"
#include "tests/support/error_of.h"

using namespace cdm;
using ::testing::HasSubstr;

namespace {

template <class Settings>
Settings preset(const std::string& algo, const std::string& name, const std::string& env) {
  auto c = experiments::make_run_config(algo);
  experiments::apply_preset(c, name, env);
  return c.settings<Settings>();
}

}  // namespace

TEST(Presets, MbpoPaperIsJannermsMbpo) {
  for (const std::string env : {"pendulum", "half_cheetah", "walker2d"}) {
    const auto p = preset<baselines::MbpoSettings>("mbpo", "paper", env);
    // examples/config/<env>/0.py and examples/development/variants.py of jannerm/mbpo.
    EXPECT_EQ(p.schedule.warmup_steps, 5000) << env;           // n_initial_exploration_steps
    EXPECT_EQ(p.schedule.iteration_steps, 250) << env;         // model_train_freq
    EXPECT_EQ(p.schedule.rollout_batch, 100000) << env;        // rollout_batch_size 100e3
    EXPECT_EQ(p.schedule.epoch_steps, 1000) << env;            // epoch_length
    EXPECT_EQ(p.schedule.model_retain_epochs, 1) << env;       // model_retain_epochs
    EXPECT_DOUBLE_EQ(p.schedule.real_ratio, 0.05) << env;      // real_ratio
    EXPECT_EQ(p.schedule.rollout_min_epoch, 20) << env;        // rollout_schedule [20, 150, 1, 1]
    EXPECT_EQ(p.schedule.rollout_max_epoch, 150) << env;
    EXPECT_EQ(p.schedule.rollout_min_length, 1) << env;
    EXPECT_EQ(p.schedule.rollout_max_length, 1) << env;
    EXPECT_EQ(p.sac.hidden_width, 256) << env;                 // hidden_layer_sizes (256, 256)
    EXPECT_EQ(p.sac.hidden_layers, 2) << env;
    EXPECT_DOUBLE_EQ(p.sac.lr, 3e-4) << env;                   // lr
    EXPECT_EQ(p.sac.batch_size, 256) << env;                   // batch_size
    EXPECT_DOUBLE_EQ(p.sac.tau, 5e-3) << env;                  // tau
    EXPECT_DOUBLE_EQ(p.sac.gamma, 0.99) << env;                // discount
    EXPECT_EQ(p.model.members, 7) << env;                      // num_networks
    EXPECT_EQ(p.model.elites, 5) << env;                       // num_elites
    EXPECT_EQ(p.model.hidden, 200) << env;                     // constructor.py hidden_dim
    EXPECT_EQ(p.model.layers, 4) << env;
    EXPECT_TRUE(p.model.learn_logvar_bounds) << env;           // bnn.py trains max/min_logvar
    EXPECT_DOUBLE_EQ(p.model.logvar_bound_penalty, 0.01) << env;
    EXPECT_DOUBLE_EQ(p.model_train.lr, 1e-3) << env;           // constructor.py learning_rate
    EXPECT_EQ(p.model_train.batch_size, 256) << env;           // mbpo.py _train_model batch_size
    EXPECT_DOUBLE_EQ(p.model_train.holdout_ratio, 0.2) << env; // holdout_ratio
    EXPECT_EQ(p.model_train.max_holdout, 5000) << env;         // max_logging
    EXPECT_EQ(p.model_train.patience, 6) << env;               // epochs_since_update > 5
    EXPECT_DOUBLE_EQ(p.model_train.improvement, 0.01) << env;  // improvement > 0.01
    EXPECT_EQ(p.model_train.max_epochs, 0) << env;             // max_epochs None
  }
  const auto pendulum = preset<baselines::MbpoSettings>("mbpo", "paper", "pendulum");
  EXPECT_TRUE(pendulum.sac.target_entropy_auto);  // target_entropy 'auto' = −dim(u)
  EXPECT_EQ(pendulum.schedule.updates_per_step, 20);
  const auto cheetah = preset<baselines::MbpoSettings>("mbpo", "paper", "half_cheetah");
  EXPECT_EQ(cheetah.schedule.updates_per_step, 40);  // halfcheetah/0.py n_train_repeat 40
  EXPECT_FALSE(cheetah.sac.target_entropy_auto);      // halfcheetah/0.py target_entropy -3
  EXPECT_DOUBLE_EQ(cheetah.sac.target_entropy, -3.0);
  const auto walker = preset<baselines::MbpoSettings>("mbpo", "paper", "walker2d");
  EXPECT_EQ(walker.schedule.updates_per_step, 20);  // walker2d/0.py n_train_repeat 20
  EXPECT_FALSE(walker.sac.target_entropy_auto);     // walker2d/0.py target_entropy -3
  EXPECT_DOUBLE_EQ(walker.sac.target_entropy, -3.0);
  // The efficient HalfCheetah file keeps jannerm's target entropy too.
  const auto fast = preset<baselines::MbpoSettings>("mbpo", "efficient", "half_cheetah");
  EXPECT_FALSE(fast.sac.target_entropy_auto);
  EXPECT_DOUBLE_EQ(fast.sac.target_entropy, -3.0);
  EXPECT_TRUE(fast.model.learn_logvar_bounds);
}

TEST(Presets, PetsPaperIsMbrlLibsPets) {
  // mbrl-lib overrides/pets_cartpole.yaml, algorithm/pets.yaml, dynamics_model/gaussian_mlp_ensemble.yaml.
  const auto p = preset<baselines::PetsSettings>("pets", "paper", "cartpole_continuous");
  EXPECT_EQ(p.schedule.warmup_steps, 200);  // trial_length
  EXPECT_EQ(p.schedule.train_every, 50);    // freq_train_model
  EXPECT_EQ(p.planner.horizon, 15);         // planning_horizon
  EXPECT_EQ(p.planner.iterations, 5);       // cem_num_iters
  EXPECT_EQ(p.planner.population, 350);     // cem_population_size
  EXPECT_DOUBLE_EQ(p.planner.elite_ratio, 0.1);
  EXPECT_DOUBLE_EQ(p.planner.alpha, 0.1);
  EXPECT_EQ(p.planner.particles, 20);  // num_particles
  EXPECT_DOUBLE_EQ(p.model_train.lr, 7.5e-4);
  EXPECT_DOUBLE_EQ(p.model_train.weight_decay, 3e-5);
  EXPECT_EQ(p.model_train.batch_size, 256);
  EXPECT_DOUBLE_EQ(p.model_train.holdout_ratio, 0.0);  // validation_ratio 0
  EXPECT_EQ(p.model_train.max_epochs, 25);             // num_epochs_train_model
  EXPECT_EQ(p.model_train.patience, 25);
  EXPECT_EQ(p.model.members, 7);
  EXPECT_EQ(p.model.elites, 5);
  EXPECT_EQ(p.model.layers, 4);
  EXPECT_EQ(p.model.hidden, 200);
  EXPECT_FALSE(p.model.learn_logvar_bounds);  // learn_logvar_bounds: false
  // overrides/pets_halfcheetah.yaml as of its normalisation fix (mbrl-lib c6ebdec).
  const auto h = preset<baselines::PetsSettings>("pets", "paper", "half_cheetah");
  EXPECT_EQ(h.schedule.warmup_steps, 1000);  // trial_length 1000
  EXPECT_EQ(h.schedule.train_every, 1000);   // freq_train_model 1000
  EXPECT_DOUBLE_EQ(h.model_train.lr, 2.8e-4);            // model_lr 0.00028
  EXPECT_DOUBLE_EQ(h.model_train.weight_decay, 1e-4);    // model_wd 0.00010
  EXPECT_EQ(h.model_train.batch_size, 32);               // model_batch_size 32
  EXPECT_DOUBLE_EQ(h.model_train.holdout_ratio, 0.0);    // validation_ratio 0
  EXPECT_EQ(h.model_train.max_epochs, 12);               // num_epochs_train_model 12
  EXPECT_EQ(h.model_train.patience, 12);                 // patience 12
  EXPECT_EQ(h.planner.horizon, 30);                      // planning_horizon 30
  EXPECT_EQ(h.planner.iterations, 5);                    // cem_num_iters 5
  EXPECT_EQ(h.planner.population, 400);                  // cem_population_size 400
  EXPECT_DOUBLE_EQ(h.planner.elite_ratio, 0.16);         // cem_elite_ratio 0.16
  EXPECT_DOUBLE_EQ(h.planner.alpha, 0.12);               // cem_alpha 0.12
  EXPECT_FALSE(h.model.learn_logvar_bounds);
  EXPECT_FALSE(preset<baselines::PetsSettings>("pets", "efficient", "pendulum").model.learn_logvar_bounds);
}

TEST(Presets, CpoPaperIsOmniSafesCpo) {
  // omnisafe/configs/on-policy/CPO.yaml (defaults) and the line search of second_order/cpo.py.
  auto c = experiments::make_run_config("cpo");
  experiments::apply_preset(c, "paper", "half_cheetah");
  EXPECT_TRUE(c.env.cost);
  const auto& p = c.settings<baselines::CpoSettings>();
  EXPECT_EQ(p.schedule.num_envs, 1);             // vector_env_nums 1
  EXPECT_EQ(p.schedule.rollout_steps, 20000);    // steps_per_epoch 20000
  EXPECT_TRUE(p.schedule.normalize_obs);         // obs_normalize True
  EXPECT_FALSE(p.schedule.normalize_reward);     // reward_normalize False
  EXPECT_DOUBLE_EQ(p.cpo.max_kl, 0.01);          // target_kl
  EXPECT_EQ(p.cpo.cg_iters, 15);                 // cg_iters
  EXPECT_DOUBLE_EQ(p.cpo.cg_damping, 0.1);       // cg_damping
  EXPECT_DOUBLE_EQ(p.cpo.cost_limit, 25.0);      // cost_limit
  EXPECT_DOUBLE_EQ(p.cpo.gamma, 0.99);           // gamma
  EXPECT_DOUBLE_EQ(p.cpo.cost_gamma, 0.99);      // cost_gamma
  EXPECT_DOUBLE_EQ(p.cpo.gae_lambda, 0.95);      // lam
  EXPECT_DOUBLE_EQ(p.cpo.cost_lambda, 0.95);     // lam_c
  EXPECT_EQ(p.cpo.hidden_width, 64);             // hidden_sizes [64, 64]
  EXPECT_EQ(p.cpo.hidden_layers, 2);
  EXPECT_DOUBLE_EQ(p.cpo.value_lr, 1e-3);        // critic lr 0.001
  EXPECT_EQ(p.cpo.value_epochs, 10);             // update_iters 10
  EXPECT_EQ(p.schedule.rollout_steps / p.cpo.value_minibatches, 128);  // batch_size 128
  EXPECT_EQ(p.cpo.backtrack_iters, 20);          // _cpo_search_step(total_steps=20)
  EXPECT_DOUBLE_EQ(p.cpo.backtrack_coef, 0.8);   // decay 0.8
  EXPECT_DOUBLE_EQ(p.cpo.init_log_std, 0.0);     // gaussian_learning_actor log_std zeros
}

TEST(Presets, SacPaperIsPublishedSacAndTheCdmScheduleHasItsOwnName) {
  // Haarnoja et al. 2018, Table 1; softlearning's variants (jannerm/mbpo examples/development/variants.py).
  for (const std::string env : {"pendulum", "half_cheetah", "walker2d", "reacher"}) {
    auto c = experiments::make_run_config("sac");
    experiments::apply_preset(c, "paper", env);
    const auto& p = c.settings<agents::SacSettings>();
    EXPECT_EQ(p.schedule.updates_per_step, 1) << env;  // one gradient step per env step
    EXPECT_EQ(p.schedule.policy_updates, 0) << env;
    EXPECT_EQ(p.schedule.warmup_steps, 5000) << env;   // n_initial_exploration_steps 5000
    EXPECT_EQ(p.schedule.replay_capacity, 1000000) << env;
    EXPECT_EQ(p.sac.hidden_width, 256) << env;
    EXPECT_EQ(p.sac.hidden_layers, 2) << env;
    EXPECT_DOUBLE_EQ(p.sac.lr, 3e-4) << env;
    EXPECT_EQ(p.sac.batch_size, 256) << env;
    EXPECT_DOUBLE_EQ(p.sac.tau, 0.005) << env;
    EXPECT_DOUBLE_EQ(p.sac.gamma, 0.99) << env;
    EXPECT_TRUE(p.sac.target_entropy_auto) << env;
    EXPECT_TRUE(p.sac.learn_alpha) << env;
    EXPECT_DOUBLE_EQ(p.sac.grad_clip, 0.0) << env;
  }
  // The CDM paper's schedule for SAC (Appendix C.2), under its own name.
  auto c = experiments::make_run_config("sac");
  experiments::apply_preset(c, "cdm_schedule", "half_cheetah");
  const auto& s = c.settings<agents::SacSettings>();
  EXPECT_EQ(s.schedule.updates_per_step, 0);
  EXPECT_EQ(s.schedule.policy_updates, 50);
  EXPECT_EQ(s.schedule.iteration_steps, 10000);
  EXPECT_DOUBLE_EQ(s.sac.lr, 1e-3);
  EXPECT_THAT(experiments::preset_names("sac"), ::testing::IsSupersetOf({"cdm_schedule", "efficient", "paper"}));
}
