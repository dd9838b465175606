// MBPO: the rollout-length schedule, the model buffer, its settings' errors, a NaN in the model.

#include <cmath>
#include <limits>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "baselines/mbpo/mbpo.h"
#include "cdm/core/config.h"
#include "cdm/core/error.h"
#include "experiments/algorithms.h"
#include "experiments/presets.h"
#include "tests/support/error_of.h"
#include "tests/support/tiny_config.h"

using namespace cdm;
using ::testing::HasSubstr;
using test::error_of;

TEST(Mbpo, RolloutLengthFollowsTheLinearScheduleOfTheEpochsAfterTheWarmUp) {
  // jannerm/mbpo's Hopper schedule [20, 150, 1, 15] after 5,000 exploration steps.
  baselines::MbpoSchedule s;
  s.warmup_steps = 5000;
  s.epoch_steps = 1000;
  s.rollout_min_length = 1;
  s.rollout_max_length = 15;
  s.rollout_min_epoch = 20;
  s.rollout_max_epoch = 150;
  EXPECT_EQ(baselines::mbpo_rollout_length(s, 0), 1);
  EXPECT_EQ(baselines::mbpo_rollout_length(s, 4999), 1);
  EXPECT_EQ(baselines::mbpo_rollout_length(s, 25999), 1);    // epoch 20
  EXPECT_EQ(baselines::mbpo_rollout_length(s, 39000), 2);    // epoch 34: 1 + 14/130 · 14 = 2.51
  EXPECT_EQ(baselines::mbpo_rollout_length(s, 90000), 8);    // epoch 85: 1 + 65/130 · 14
  EXPECT_EQ(baselines::mbpo_rollout_length(s, 150000), 14);  // epoch 145: 1 + 125/130 · 14 = 14.46
  EXPECT_EQ(baselines::mbpo_rollout_length(s, 155000), 15);  // epoch 150
  EXPECT_EQ(baselines::mbpo_rollout_length(s, 500000), 15);
}

TEST(Mbpo, AGrowingScheduleLengthensTheRolloutsEpochByEpochAfterTheWarmUp) {
  // Warm-up 300 steps, epochs of 100 steps, k from 1 at epoch 0 to 3 at epoch 2.
  auto config = test::tiny_config("pendulum", "mbpo");
  auto& s = config.settings<baselines::MbpoSettings>().schedule;
  s.epoch_steps = 100;
  s.rollout_min_epoch = 0;
  s.rollout_max_epoch = 2;
  s.rollout_min_length = 1;
  s.rollout_max_length = 3;
  config.steps = 700;
  auto mbpo = baselines::Mbpo(config, torch::kCPU);
  for (int i = 0; i < 3; ++i) mbpo.iterate();  // the warm-up
  std::vector<double> lengths;
  for (int i = 0; i < 4; ++i) {
    const auto stats = mbpo.iterate();
    lengths.push_back(stats.value("rollout_length"));
    // Each training rolls 100 start states k steps (Pendulum never terminates); the buffer keeps one
    // epoch (one training) of them.
    EXPECT_EQ(stats.value("model_rows"), 100.0 * lengths.back()) << "iteration " << i + 4;
  }
  EXPECT_EQ(lengths, (std::vector<double>{1, 2, 3, 3}));
}

TEST(Mbpo, TheSettingsDefaultToThePublishedScheduleAndTheDefaultPresetIsSmaller) {
  // Without a preset, MBPO's schedule is the published one (the paper preset; its values against
  // jannerm/mbpo are checked in tests/experiments/presets_test.cpp).
  const auto defaults = experiments::make_run_config("mbpo").settings<baselines::MbpoSettings>();
  auto paper = experiments::make_run_config("mbpo");
  experiments::apply_preset(paper, "paper", "pendulum");
  const auto& p = paper.settings<baselines::MbpoSettings>();
  const auto& d = defaults.schedule;
  EXPECT_EQ(d.warmup_steps, p.schedule.warmup_steps);
  EXPECT_EQ(d.iteration_steps, p.schedule.iteration_steps);
  EXPECT_EQ(d.updates_per_step, p.schedule.updates_per_step);
  EXPECT_EQ(d.rollout_batch, p.schedule.rollout_batch);
  EXPECT_EQ(d.rollout_min_length, p.schedule.rollout_min_length);
  EXPECT_EQ(d.rollout_max_length, p.schedule.rollout_max_length);
  EXPECT_EQ(d.rollout_min_epoch, p.schedule.rollout_min_epoch);
  EXPECT_EQ(d.rollout_max_epoch, p.schedule.rollout_max_epoch);
  EXPECT_EQ(d.epoch_steps, p.schedule.epoch_steps);
  EXPECT_EQ(d.model_retain_epochs, p.schedule.model_retain_epochs);
  EXPECT_DOUBLE_EQ(d.real_ratio, p.schedule.real_ratio);
  EXPECT_EQ(defaults.model.members, p.model.members);
  EXPECT_EQ(defaults.model.elites, p.model.elites);
  EXPECT_EQ(defaults.model.layers, p.model.layers);
  EXPECT_EQ(defaults.model.hidden, p.model.hidden);
  EXPECT_EQ(defaults.sac.hidden_width, p.sac.hidden_width);
  EXPECT_DOUBLE_EQ(defaults.sac.lr, p.sac.lr);
  // The preset a run gets when it names none is `efficient`, sized down from the published one.
  EXPECT_EQ(experiments::default_preset("mbpo"), "efficient");
  auto efficient = experiments::make_run_config("mbpo");
  experiments::apply_preset(efficient, "", "pendulum");
  const auto& e = efficient.settings<baselines::MbpoSettings>();
  EXPECT_LT(e.schedule.rollout_batch, p.schedule.rollout_batch);
  EXPECT_LT(e.schedule.updates_per_step, p.schedule.updates_per_step);
  EXPECT_LT(e.schedule.warmup_steps, p.schedule.warmup_steps);
}

TEST(Mbpo, ConfigErrorsNameTheKey) {
  auto c = experiments::make_run_config("mbpo");
  config::apply_override(c, "model.members=3");
  config::apply_override(c, "model.elites=5");
  EXPECT_THAT(error_of([&] { config::validate_all(c); }), HasSubstr("'model.elites'"));
  auto d = experiments::make_run_config("mbpo");
  config::apply_override(d, "model.propagation=ts_inf");
  EXPECT_THAT(error_of([&] { config::validate_all(d); }), HasSubstr("'model.propagation'"));
  auto e = experiments::make_run_config("mbpo");
  EXPECT_THAT(error_of([&] { config::apply_override(e, "schedule.rollout_min_length=0"); }),
              HasSubstr("schedule.rollout_min_length"));
}

TEST(Mbpo, TrainsTheModelEveryIterationAndFillsTheModelBuffer) {
  auto config = test::tiny_config("pendulum", "mbpo");
  auto mbpo = baselines::Mbpo(config, torch::kCPU);
  agents::IterationStats s;
  for (int i = 0; i < 3; ++i) {
    s = mbpo.iterate();
    EXPECT_TRUE(std::isnan(s.value("model_loss"))) << "warm-up iteration " << i + 1;
  }
  EXPECT_EQ(mbpo.learner().updates(), 0);  // no SAC update before the first model
  s = mbpo.iterate();
  EXPECT_TRUE(std::isfinite(s.value("model_loss")));
  EXPECT_TRUE(std::isfinite(s.value("q_loss")));
  EXPECT_EQ(s.value("model_rows"), 100.0);  // 100 rollouts of length 1
  EXPECT_EQ(mbpo.learner().updates(), 100);  // one per env step of the iteration
  // Capacity: retain 1 epoch (1000 / 100 iterations) of 100 rollouts of length 1.
  EXPECT_EQ(mbpo.rollouts().buffer().capacity(), 1000);
  for (int i = 0; i < 2; ++i) s = mbpo.iterate();
  EXPECT_EQ(s.value("model_rows"), 300.0);
}

TEST(Mbpo, ANanInTheModelStopsTheRunNamingTheIteration) {
  auto config = test::tiny_config("pendulum", "mbpo");
  auto& s = config.settings<baselines::MbpoSettings>();
  s.model_train.max_epochs = 1;
  s.model_train.lr = 1e-12;  // the fit keeps the poisoned weights
  auto mbpo = baselines::Mbpo(config, torch::kCPU);
  for (int i = 0; i < 3; ++i) mbpo.iterate();
  {
    torch::NoGradGuard no_grad;
    for (const auto& p : mbpo.model()->named_parameters()) {
      if (p.key() == "out.bias") p.value().fill_(std::numeric_limits<float>::quiet_NaN());
    }
  }
  const auto msg = error_of([&] { mbpo.iterate(); });
  EXPECT_THAT(msg, HasSubstr("iteration 4"));
  EXPECT_THAT(msg, HasSubstr("not finite"));
}
