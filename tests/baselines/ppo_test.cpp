// PPO's clipped surrogate: no gradient where the clipped term binds outside [1 − ε, 1 + ε]; the
// update: its passes and minibatches, the early stop at the target KL, the learning-rate
// annealing, and the surrogate of its rollout improved.

#include <cmath>

#include <gtest/gtest.h>

#include "baselines/ppo/ppo.h"
#include "tests/support/tiny_config.h"

using namespace cdm;
using cdm::baselines::ppo_clip_loss;

TEST(Ppo, ClippedObjectiveHasNoGradientOutsideTheClipRange) {
  // Ratios 1.5 (A > 0), 0.5 (A < 0): clipped, no gradient; 1.5 (A < 0), 0.5 (A > 0), 1.1 (A > 0):
  // the unclipped term is the minimum, gradient ρ·A/B.
  const std::vector<double> ratios{1.5, 0.5, 1.5, 0.5, 1.1};
  const std::vector<double> adv{1.0, -1.0, -1.0, 1.0, 2.0};
  auto old = torch::zeros({5}, torch::kDouble);
  auto logp = torch::log(torch::tensor(ratios, torch::kDouble)).requires_grad_(true);
  const auto A = torch::tensor(adv, torch::kDouble);
  const auto loss = ppo_clip_loss(logp, old, A, 0.2);
  loss.backward();
  const auto grad = logp.grad();
  EXPECT_EQ(grad[0].item<double>(), 0.0);
  EXPECT_EQ(grad[1].item<double>(), 0.0);
  for (int i = 2; i < 5; ++i) EXPECT_NEAR(grad[i].item<double>(), -ratios[i] * adv[i] / 5.0, 1e-12) << i;
  // The loss is −mean(min(ρA, clip(ρ)A)).
  const double expected = -(1.2 * 1 + 0.8 * -1 + 1.5 * -1 + 0.5 * 1 + 1.1 * 2) / 5.0;
  EXPECT_NEAR(loss.item<double>(), expected, 1e-12);
}

TEST(Ppo, AnUpdateMakesEpochsTimesMinibatchesAdamSteps) {
  auto c = test::tiny_config("pendulum", "ppo");  // 100 steps per rollout, 2 passes of 4 minibatches
  baselines::Ppo ppo(c, torch::kCPU);
  ppo.iterate();
  EXPECT_EQ(ppo.optimizer().steps(), 8);
  ppo.iterate();
  EXPECT_EQ(ppo.optimizer().steps(), 16);
}

TEST(Ppo, TheUpdateStopsOnceTheApproximateKlExceedsTheTarget) {
  auto c = test::tiny_config("pendulum", "ppo");
  c.settings<baselines::PpoSettings>().ppo.target_kl = 1e-12;
  baselines::Ppo ppo(c, torch::kCPU);
  const auto stats = ppo.iterate();
  // The KL of a minibatch is measured before its step: 0 for the first (the rollout's own policy);
  // the second sees the first step's change, KL > 1e-12, and the passes end after its step.
  EXPECT_EQ(ppo.optimizer().steps(), 2);
  EXPECT_GT(stats.value("approx_kl"), 1e-12);
}

TEST(Ppo, TheLearningRateAnnealsLinearlyToZeroOverTheRun) {
  auto c = test::tiny_config("pendulum", "ppo");
  c.steps = 400;  // four iterations of 100 steps
  auto& s = c.settings<baselines::PpoSettings>();
  s.ppo.anneal_lr = true;
  s.ppo.lr = 1e-3;
  baselines::Ppo ppo(c, torch::kCPU);
  // CleanRL's ppo_continuous_action.py: lr · (1 − (iteration − 1) / iterations) in iteration 1, 2, …
  for (const double frac : {1.0, 0.75, 0.5, 0.25}) {
    ppo.iterate();
    EXPECT_NEAR(ppo.optimizer().lr(), 1e-3 * frac, 1e-15);
  }
}

TEST(Ppo, AnIterationImprovesTheSurrogateOfItsRollout) {
  // On its own rollout the passes raise the policy's clipped surrogate above its start (0: ρ = 1
  // and advantages normalised per minibatch), so the mean clipped loss ends negative.
  auto c = test::tiny_config("pendulum", "ppo");
  auto& s = c.settings<baselines::PpoSettings>();
  s.schedule.rollout_steps = 400;
  s.ppo.epochs = 10;
  s.ppo.minibatches = 4;
  c.steps = 400;
  baselines::Ppo ppo(c, torch::kCPU);
  torch::manual_seed(11);
  const auto stats = ppo.iterate();
  // Mean clipped loss over the minibatches: −surrogate; negative once the surrogate improves.
  EXPECT_LT(stats.value("policy_loss"), 0.0);
}
