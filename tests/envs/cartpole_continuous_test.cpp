#include "envs/cartpole_continuous.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "cdm/core/random.h"
#include "envs/registry.h"

namespace cdm::envs {
namespace {

constexpr double kTh = 0.20943951023931953;  // 12° in radians

TEST(CartPole, HandComputedStepsUseExplicitEuler) {
  CartPoleContinuous env;
  env.set_state({0, 0, 0, 0});
  auto r = env.step(std::vector<double>{1.0});
  // Explicit Euler: the positions move with the old (zero) velocities.
  EXPECT_EQ(env.state()[0], 0.0);
  EXPECT_EQ(env.state()[2], 0.0);
  EXPECT_DOUBLE_EQ(env.state()[1], 0.1951219512195122);
  EXPECT_DOUBLE_EQ(env.state()[3], -0.2926829268292683);
  EXPECT_EQ(r.reward, 1.0);
  EXPECT_FALSE(r.terminated);

  env.set_state({0.1, -0.2, 0.05, 0.3});
  r = env.step(std::vector<double>{-0.4});
  const auto s = env.state();
  EXPECT_DOUBLE_EQ(s[0], 0.096);
  EXPECT_DOUBLE_EQ(s[1], -0.2787458779853077);
  EXPECT_DOUBLE_EQ(s[2], 0.056);
  EXPECT_DOUBLE_EQ(s[3], 0.4326650749798639);
  EXPECT_EQ(r.obs, s);
}

TEST(CartPole, ActionIsClippedToUnitRange) {
  CartPoleContinuous a, b;
  a.set_state({0.1, 0.2, -0.03, 0.1});
  b.set_state({0.1, 0.2, -0.03, 0.1});
  a.step(std::vector<double>{3.0});
  b.step(std::vector<double>{1.0});
  EXPECT_EQ(a.state(), b.state());
}

TEST(CartPole, StrictThresholdsOnThePostStepState) {
  CartPoleContinuous env;
  // Exactly on the boundary after the step: not terminated.
  env.set_state({2.4, 0.0, 0.0, 0.0});
  EXPECT_FALSE(env.step(std::vector<double>{0.0}).terminated);
  env.set_state({-2.4, 0.0, 0.0, 0.0});
  EXPECT_FALSE(env.step(std::vector<double>{0.0}).terminated);
  env.set_state({0.0, 0.0, kTh, 0.0});
  EXPECT_FALSE(env.step(std::vector<double>{0.0}).terminated);
  // Just beyond: terminated.
  env.set_state({2.4, 1.0, 0.0, 0.0});
  EXPECT_TRUE(env.step(std::vector<double>{0.0}).terminated);
  env.set_state({0.0, 0.0, -kTh, -1.0});
  EXPECT_TRUE(env.step(std::vector<double>{0.0}).terminated);
  // The pre-step state being outside does not matter, only the post-step one.
  env.set_state({2.41, -1.0, 0.0, 0.0});
  EXPECT_FALSE(env.step(std::vector<double>{0.0}).terminated);
}

TEST(CartPole, TerminatingStepPaysOneThenZero) {
  CartPoleContinuous env;
  env.set_state({2.39, 1.0, 0.0, 0.0});
  const auto r = env.step(std::vector<double>{0.0});
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(r.reward, 1.0);
  const auto after = env.step(std::vector<double>{0.0});
  EXPECT_EQ(after.reward, 0.0);
}

TEST(CartPole, ResetWithinFiveHundredths) {
  CartPoleContinuous env;
  env.seed(2);
  double obs[4];
  for (int i = 0; i < 2000; ++i) {
    env.reset_into(obs);
    for (double v : obs) {
      ASSERT_GE(v, -0.05);
      ASSERT_LT(v, 0.05);
    }
  }
}

TEST(CartPole, BatchedRewardAndTerminationAgreeWithStep) {
  CartPoleContinuous env;
  Rng rng(4);
  const int n = 1000;
  auto obs = torch::empty({n, 4}, torch::kDouble), act = torch::empty({n, 1}, torch::kDouble);
  auto next = torch::empty({n, 4}, torch::kDouble), rew = torch::empty({n}, torch::kDouble);
  auto term = torch::empty({n}, torch::kBool);
  int terminal_count = 0;
  for (int i = 0; i < n; ++i) {
    std::vector<double> s = {rng.uniform(-2.4, 2.4), rng.uniform(-3, 3), rng.uniform(-kTh, kTh),
                             rng.uniform(-3, 3)};
    env.set_state(s);
    const double a = rng.uniform(-1.5, 1.5);
    double o2[4];
    const auto info = env.step_into(&a, o2);
    for (int j = 0; j < 4; ++j) {
      obs[i][j] = s[j];
      next[i][j] = o2[j];
    }
    act[i][0] = a;
    rew[i] = info.reward;
    term[i] = info.terminated;
    terminal_count += info.terminated;
  }
  EXPECT_GT(terminal_count, 10);  // both outcomes are exercised
  EXPECT_TRUE(torch::equal(env.terminated(next), term));
  EXPECT_TRUE(torch::equal(env.reward(obs, act, next), rew));
}

TEST(CartPole, EpisodeLengthDefaultsTo200AndIsConfigurable) {
  auto env = make_env("cartpole_continuous");
  EXPECT_EQ(env->spec().max_episode_steps, 200);
  EnvOptions opts;
  opts.max_episode_steps = 7;
  opts.reset_noise = 0.0;
  auto short_env = make_env("cartpole_continuous", opts);
  short_env->reset(1);
  for (int t = 1; t <= 7; ++t) {
    const auto r = short_env->step(std::vector<double>{0.0});
    ASSERT_FALSE(r.terminated);
    ASSERT_EQ(r.truncated, t == 7);
  }
}

TEST(CartPole, SameSeedBitwiseSameRollout) {
  auto run = [](uint64_t seed) {
    auto env = make_env("cartpole_continuous");
    std::vector<double> trace = env->reset(seed);
    Rng rng(seed);
    for (int t = 0; t < 200; ++t) {
      const auto r = env->step(std::vector<double>{rng.uniform(-1, 1)});
      trace.insert(trace.end(), r.obs.begin(), r.obs.end());
      if (r.terminated) break;
    }
    return trace;
  };
  EXPECT_EQ(run(3), run(3));
  EXPECT_NE(run(3), run(4));
}

}  // namespace
}  // namespace cdm::envs
