#include "envs/pendulum.h"

#include <cmath>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "envs/registry.h"

namespace cdm::envs {
namespace {

StepResult step_from(Pendulum& env, double th, double thd, double u) {
  env.set_state({th, thd});
  return env.step(std::vector<double>{u});
}

TEST(Pendulum, HandComputedStep) {
  Pendulum env;
  const auto r = step_from(env, 0.5, 0.2, 1.0);
  // cost = 0.5² + 0.1·0.2² + 0.001·1² from the pre-update state.
  EXPECT_DOUBLE_EQ(r.reward, -0.255);
  // θ̇' = 0.2 + (15 sin 0.5 + 3·1)·0.05 ; θ' = 0.5 + θ̇'·0.05 (semi-implicit).
  EXPECT_DOUBLE_EQ(env.state()[1], 0.7095691539531523);
  EXPECT_DOUBLE_EQ(env.state()[0], 0.5354784576976577);
  EXPECT_DOUBLE_EQ(r.obs[0], std::cos(0.5354784576976577));
  EXPECT_DOUBLE_EQ(r.obs[1], std::sin(0.5354784576976577));
  EXPECT_DOUBLE_EQ(r.obs[2], 0.7095691539531523);
  EXPECT_FALSE(r.terminated);
  EXPECT_FALSE(r.truncated);
}

TEST(Pendulum, TorqueIsClippedInDynamicsAndCost) {
  Pendulum a, b;
  const auto ra = step_from(a, 0.3, -0.1, 5.0);
  const auto rb = step_from(b, 0.3, -0.1, 2.0);
  EXPECT_EQ(ra.reward, rb.reward);
  EXPECT_EQ(a.state(), b.state());
  EXPECT_NEAR(ra.reward, -(0.09 + 0.001 + 0.004), 1e-15);
}

TEST(Pendulum, VelocityClippedBeforePositionUpdate) {
  Pendulum env;
  step_from(env, M_PI / 2, 7.9, 2.0);  // 7.9 + (15 + 6)·0.05 = 8.95 → 8
  EXPECT_EQ(env.state()[1], 8.0);
  EXPECT_DOUBLE_EQ(env.state()[0], M_PI / 2 + 8.0 * 0.05);
}

TEST(Pendulum, NegativeAngleNormalisationIsFloorMod) {
  EXPECT_DOUBLE_EQ(Pendulum::angle_normalize(-3.5), 2.7831853071795862);
  EXPECT_DOUBLE_EQ(Pendulum::angle_normalize(3 * M_PI), -M_PI);
  EXPECT_DOUBLE_EQ(Pendulum::angle_normalize(-M_PI), -M_PI);
  EXPECT_DOUBLE_EQ(Pendulum::angle_normalize(0.25), 0.25);
  Pendulum env;
  const auto r = step_from(env, -3.5, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(r.reward, -(2.7831853071795862 * 2.7831853071795862));
}

TEST(Pendulum, RewardBounds) {
  Pendulum env;
  const auto worst = step_from(env, M_PI, 8.0, 2.0);
  EXPECT_NEAR(worst.reward, -16.2736044, 1e-7);
  Rng rng(3);
  for (int i = 0; i < 10000; ++i) {
    const auto r = step_from(env, rng.uniform(-20, 20), rng.uniform(-8, 8), rng.uniform(-4, 4));
    ASSERT_LE(r.reward, 0.0);
    ASSERT_GE(r.reward, -16.2736045);
  }
}

TEST(Pendulum, BatchedRewardAgreesWithStep) {
  Pendulum env;
  Rng rng(11);
  const int n = 512;
  auto obs = torch::empty({n, 3}, torch::kDouble), act = torch::empty({n, 1}, torch::kDouble);
  auto next = torch::empty({n, 3}, torch::kDouble), want = torch::empty({n}, torch::kDouble);
  for (int i = 0; i < n; ++i) {
    env.set_state({rng.uniform(-10, 10), rng.uniform(-8, 8)});
    double o[3], o2[3];
    env.observe(o);
    const double u = rng.uniform(-3, 3);
    const auto info = env.step_into(&u, o2);
    for (int j = 0; j < 3; ++j) {
      obs[i][j] = o[j];
      next[i][j] = o2[j];
    }
    act[i][0] = u;
    want[i] = info.reward;
  }
  const auto got = env.reward(obs, act, next);
  EXPECT_TRUE(torch::allclose(got, want, 0, 1e-9)) << (got - want).abs().max().item<double>();
  EXPECT_FALSE(env.terminated(next).any().item<bool>());
  // float32 inputs work too (model rollouts).
  const auto got32 = env.reward(obs.to(torch::kFloat), act.to(torch::kFloat), next.to(torch::kFloat));
  EXPECT_EQ(got32.scalar_type(), torch::kFloat);
  EXPECT_TRUE(torch::allclose(got32.to(torch::kDouble), want, 0, 1e-3));
}

TEST(Pendulum, ResetDistributionAndNoiseScale) {
  Pendulum env;
  env.seed(5);
  double obs[3];
  for (int i = 0; i < 2000; ++i) {
    env.reset_into(obs);
    const auto s = env.state();
    ASSERT_GE(s[0], -M_PI);
    ASSERT_LT(s[0], M_PI);
    ASSERT_GE(s[1], -1.0);
    ASSERT_LT(s[1], 1.0);
  }
  EnvOptions quiet;
  quiet.reset_noise = 0.0;
  Pendulum still(quiet);
  still.reset_into(obs);
  EXPECT_EQ(still.state(), (std::vector<double>{0.0, 0.0}));
}

TEST(Pendulum, SameSeedBitwiseSameRollout) {
  auto run = [](uint64_t seed) {
    auto env = make_env("pendulum");
    std::vector<double> trace = env->reset(seed);
    Rng rng(seed + 1);
    for (int t = 0; t < 200; ++t) {
      const auto r = env->step(std::vector<double>{rng.uniform(-2, 2)});
      trace.insert(trace.end(), r.obs.begin(), r.obs.end());
      trace.push_back(r.reward);
    }
    return trace;
  };
  EXPECT_EQ(run(17), run(17));
  EXPECT_NE(run(17), run(18));
}

TEST(Pendulum, TruncatesAt200Steps) {
  auto env = make_env("pendulum");
  env->reset(0);
  for (int t = 1; t <= 200; ++t) {
    const auto r = env->step(std::vector<double>{0.0});
    ASSERT_EQ(r.truncated, t == 200) << t;
    ASSERT_FALSE(r.terminated);
  }
}

TEST(Pendulum, SetStateRejectsBadInput) {
  Pendulum env;
  EXPECT_THROW(env.set_state({1.0}), InputError);
  EXPECT_THROW(env.set_state({1.0, NAN}), InputError);
  EXPECT_THROW(env.step(std::vector<double>{1.0, 2.0}), InputError);
}

}  // namespace
}  // namespace cdm::envs
