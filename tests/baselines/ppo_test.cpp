// PPO's clipped surrogate: no gradient where the clipped term binds outside [1 − ε, 1 + ε].

#include <cmath>

#include <gtest/gtest.h>

#include "baselines/ppo/ppo.h"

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
