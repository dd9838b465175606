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

TEST(Mbpo, RolloutLengthFollowsTheLinearSchedule) {
  baselines::MbpoSchedule s;
  s.epoch_steps = 1000;
  s.rollout_min_length = 1;
  s.rollout_max_length = 15;
  s.rollout_min_epoch = 20;
  s.rollout_max_epoch = 100;
  EXPECT_EQ(baselines::mbpo_rollout_length(s, 0), 1);
  EXPECT_EQ(baselines::mbpo_rollout_length(s, 20999), 1);
  EXPECT_EQ(baselines::mbpo_rollout_length(s, 60000), 8);  // 1 + 40/80 · 14
  EXPECT_EQ(baselines::mbpo_rollout_length(s, 100000), 15);
  EXPECT_EQ(baselines::mbpo_rollout_length(s, 500000), 15);
}

TEST(Mbpo, PublishedPresetIsTheDefaultAndTheEfficientOneIsSmaller) {
  auto paper = experiments::make_run_config("mbpo");
  experiments::apply_preset(paper, "paper", "pendulum");
  const auto& p = paper.settings<baselines::MbpoSettings>();
  EXPECT_EQ(p.schedule.rollout_batch, 100000);
  EXPECT_EQ(p.schedule.updates_per_step, 20);
  EXPECT_EQ(p.schedule.warmup_steps, 5000);
  EXPECT_EQ(p.model.members, 7);
  EXPECT_EQ(p.model.elites, 5);
  EXPECT_EQ(p.model.layers, 4);
  EXPECT_DOUBLE_EQ(p.schedule.real_ratio, 0.05);
  auto cheetah = experiments::make_run_config("mbpo");
  experiments::apply_preset(cheetah, "paper", "half_cheetah");
  EXPECT_EQ(cheetah.settings<baselines::MbpoSettings>().schedule.updates_per_step, 40);
  auto efficient = experiments::make_run_config("mbpo");
  experiments::apply_preset(efficient, "", "pendulum");
  EXPECT_LT(efficient.settings<baselines::MbpoSettings>().schedule.rollout_batch, p.schedule.rollout_batch);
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
