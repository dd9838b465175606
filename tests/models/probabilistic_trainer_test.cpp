// Training of the probabilistic ensemble: the predicted variance of data with known noise, elites
// by validation error, early stopping.

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/random.h"
#include "cdm/models/probabilistic_trainer.h"

using namespace cdm;
using models::ModelTrainingConfig;
using models::ProbabilisticEnsemble;
using models::ProbabilisticEnsembleConfig;
using models::ProbabilisticTrainer;

namespace {

// y = x + N(0, σ²) in one dimension, with an action that does not matter.
data::Batch noisy_identity(int64_t n, double sigma) {
  data::Batch b;
  b.obs = torch::rand({n, 1}) * 2 - 1;
  b.act = torch::rand({n, 1}) * 2 - 1;
  b.next_obs = b.obs + sigma * torch::randn({n, 1});
  b.reward = torch::zeros({n});
  b.terminated = torch::zeros({n});
  return b;
}

ProbabilisticEnsembleConfig small_trainer_config(int members, int elites) {
  ProbabilisticEnsembleConfig c;
  c.members = members;
  c.elites = elites;
  c.hidden = 32;
  c.layers = 2;
  return c;
}

}  // namespace

TEST(ProbabilisticTrainer, LearnsTheVarianceOfKnownNoise) {
  torch::manual_seed(0);
  const double sigma = 0.1;
  const auto data = noisy_identity(4000, sigma);
  ProbabilisticEnsemble m(1, 1, false, small_trainer_config(3, 2));
  ModelTrainingConfig c;
  c.lr = 3e-3;
  c.batch_size = 64;
  c.max_epochs = 150;
  c.patience = 150;
  ProbabilisticTrainer trainer(m, c);
  Rng rng(1);
  const auto fit = trainer.fit(data, rng);
  EXPECT_EQ(fit.epochs, 150);
  const auto test = noisy_identity(1000, sigma);
  const auto pred = m->predict(test.obs, test.act, m->elites());
  const double var = torch::exp(pred.logvar).mean().item<double>();
  EXPECT_NEAR(var, sigma * sigma, 0.1 * sigma * sigma) << "predicted variance " << var;
  EXPECT_LT(pred.mean.abs().mean().item<double>(), 0.03);
}

TEST(ProbabilisticTrainer, ElitesAreTheMembersOfLowestValidationError) {
  torch::manual_seed(2);
  const auto data = noisy_identity(500, 0.05);
  ProbabilisticEnsemble m(1, 1, false, small_trainer_config(5, 3));
  // Members 1 and 4 start far off and cannot recover at this learning rate.
  {
    torch::NoGradGuard no_grad;
    for (const auto& p : m->named_parameters()) {
      if (p.key().rfind("out.", 0) == 0) {
        p.value()[1].add_(5.0);
        p.value()[4].add_(3.0);
      }
    }
  }
  ModelTrainingConfig c;
  c.lr = 1e-6;
  c.max_epochs = 1;
  ProbabilisticTrainer trainer(m, c);
  Rng rng(3);
  const auto fit = trainer.fit(data, rng);
  ASSERT_EQ(fit.holdout.size(0), 100);  // 20 % of 500
  // The reported scores are those of the kept weights on the held-out rows.
  const auto h = fit.holdout;
  const auto mse = m->member_mse(data.obs.index_select(0, h), data.act.index_select(0, h),
                                 data.next_obs.index_select(0, h), data.reward.index_select(0, h));
  EXPECT_TRUE(torch::allclose(mse, fit.val_mse, 1e-5, 1e-7));
  const auto elites = std::get<0>(torch::sort(m->elites()));
  EXPECT_TRUE(torch::equal(elites, torch::tensor({0, 2, 3}, torch::kLong))) << m->elites();
  EXPECT_TRUE(torch::equal(fit.elites, m->elites()));
  const double worst_elite = fit.val_mse.index_select(0, fit.elites).max().item<double>();
  EXPECT_LT(worst_elite, fit.val_mse[4].item<double>());
  EXPECT_LT(worst_elite, fit.val_mse[1].item<double>());
}

TEST(ProbabilisticTrainer, StopsEarlyWhenValidationStopsImproving) {
  torch::manual_seed(4);
  const auto data = noisy_identity(400, 0.1);
  ProbabilisticEnsemble m(1, 1, false, small_trainer_config(2, 1));
  ModelTrainingConfig c;
  c.lr = 1e-2;
  c.patience = 3;
  c.improvement = 0.5;  // only halvings count: the fit stops soon
  ProbabilisticTrainer trainer(m, c);
  Rng rng(5);
  const auto fit = trainer.fit(data, rng);
  EXPECT_GE(fit.epochs, 3);
  EXPECT_LT(fit.epochs, 60);
  EXPECT_TRUE(std::isfinite(fit.train_loss));
}

TEST(ProbabilisticTrainer, WithoutHoldOutTheTrainingRowsValidate) {
  torch::manual_seed(6);
  const auto data = noisy_identity(200, 0.1);
  ProbabilisticEnsemble m(1, 1, false, small_trainer_config(3, 2));
  ModelTrainingConfig c;
  c.holdout_ratio = 0.0;
  c.max_epochs = 2;
  ProbabilisticTrainer trainer(m, c);
  Rng rng(7);
  const auto fit = trainer.fit(data, rng);
  EXPECT_EQ(fit.holdout.size(0), 0);
  EXPECT_EQ(fit.epochs, 2);
  ASSERT_EQ(fit.val_mse.size(0), 3);
  // The validation scores are the kept weights' errors on every training row, and the elites the
  // two members of lowest score.
  const auto on_training_rows = m->member_mse(data.obs, data.act, data.next_obs, data.reward);
  EXPECT_TRUE(torch::allclose(fit.val_mse, on_training_rows, 1e-5, 1e-7)) << fit.val_mse << on_training_rows;
  const auto order = std::get<1>(torch::sort(on_training_rows));
  EXPECT_TRUE(torch::equal(std::get<0>(torch::sort(fit.elites)), std::get<0>(torch::sort(order.narrow(0, 0, 2)))));
  EXPECT_TRUE(torch::equal(m->elites(), fit.elites));
  // A fit with a hold-out scores other rows: its scores differ from the training rows' errors.
  ModelTrainingConfig h = c;
  h.holdout_ratio = 0.25;
  ProbabilisticEnsemble m2(1, 1, false, small_trainer_config(3, 2));
  ProbabilisticTrainer held(m2, h);
  const auto fit2 = held.fit(data, rng);
  EXPECT_EQ(fit2.holdout.size(0), 50);
  const auto all_rows = m2->member_mse(data.obs, data.act, data.next_obs, data.reward);
  const auto held_rows = m2->member_mse(data.obs.index_select(0, fit2.holdout), data.act.index_select(0, fit2.holdout),
                                        data.next_obs.index_select(0, fit2.holdout),
                                        data.reward.index_select(0, fit2.holdout));
  EXPECT_TRUE(torch::allclose(fit2.val_mse, held_rows, 1e-5, 1e-7));
  EXPECT_FALSE(torch::allclose(fit2.val_mse, all_rows, 1e-5, 1e-7));
}

TEST(RandomPermutation, IsAPermutation) {
  Rng rng(8);
  const auto p = models::random_permutation(1000, rng);
  EXPECT_TRUE(torch::equal(std::get<0>(torch::sort(p)), torch::arange(1000, torch::kLong)));
  EXPECT_FALSE(torch::equal(p, torch::arange(1000, torch::kLong)));
}
