// TD3: clipped target-smoothing noise, target actions inside the box, delayed actor updates.

#include <gtest/gtest.h>

#include "baselines/td3/td3_learner.h"
#include "cdm/core/random.h"

using namespace cdm;
using namespace cdm::baselines;

namespace {

data::Batch random_batch(int64_t b, int64_t n, int64_t m) {
  return {torch::randn({b, n}), torch::rand({b, m}) * 4 - 2, torch::randn({b}), torch::randn({b, n}),
          torch::zeros({b})};
}

Td3Config small() {
  Td3Config c;
  c.hidden_width = 16;
  c.batch_size = 32;
  return c;
}

}  // namespace

TEST(Td3, TargetSmoothingNoiseIsClipped) {
  seed_torch(1);
  const auto noise = smoothing_noise(torch::zeros({10000}), 5.0, 0.5);
  EXPECT_LE(noise.abs().max().item<double>(), 0.5);
  // With σ ≫ clip most draws sit at the clip.
  EXPECT_GT((noise.abs() == 0.5).to(torch::kFloat).mean().item<double>(), 0.8);
  EXPECT_LT(noise.mean().abs().item<double>(), 0.05);
}

TEST(Td3, TargetActionsStayWithinTheClipOfTheTargetActorAndTheBox) {
  seed_torch(2);
  auto c = small();
  c.policy_noise = 10.0;
  c.noise_clip = 0.5;
  Td3Learner learner(3, 1, {-2.0}, {2.0}, c, torch::kCPU);
  const auto obs = torch::randn({2000, 3});
  const auto target = learner.target_actions(obs);
  const auto mu = learner.act(obs);  // target actor = actor before any update
  EXPECT_LE((target - mu).abs().max().item<double>(), 0.5 * 2.0 + 1e-5);  // clip × half-width
  EXPECT_LE(target.abs().max().item<double>(), 2.0 + 1e-6);
  EXPECT_GT((target - mu).abs().max().item<double>(), 0.9);
}

TEST(Td3, UpdatesTheActorEveryPolicyDelayCriticUpdates) {
  seed_torch(3);
  Td3Learner learner(3, 1, {-2.0}, {2.0}, small(), torch::kCPU);
  const auto batch = random_batch(32, 3, 1);
  const auto before = learner.actor()->parameters()[0].clone();
  const auto s1 = learner.update(batch);
  EXPECT_FALSE(s1.actor_stepped);
  EXPECT_TRUE(torch::equal(before, learner.actor()->parameters()[0]));
  const auto s2 = learner.update(batch);
  EXPECT_TRUE(s2.actor_stepped);
  EXPECT_FALSE(torch::equal(before, learner.actor()->parameters()[0]));
  EXPECT_TRUE(std::isfinite(s2.policy_loss.item<double>()));
  EXPECT_EQ(learner.updates(), 2);
}
