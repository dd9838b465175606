#include "envs/wrappers.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "cdm/core/error.h"
#include "envs/pendulum.h"
#include "envs/registry.h"

namespace cdm::envs {
namespace {

TEST(RescaleAction, MapsUnitRangeOntoBounds) {
  RescaleAction env(std::make_unique<Pendulum>());
  EXPECT_EQ(env.spec().act_low, std::vector<double>{-1.0});
  EXPECT_EQ(env.spec().act_high, std::vector<double>{1.0});
  Pendulum direct;
  env.set_state({0.4, 0.1});
  direct.set_state({0.4, 0.1});
  const auto a = env.step(std::vector<double>{0.5});
  const auto b = direct.step(std::vector<double>{1.0});
  EXPECT_EQ(a.obs, b.obs);
  EXPECT_EQ(a.reward, b.reward);
  const auto obs = torch::tensor({{std::cos(0.4), std::sin(0.4), 0.1}}, torch::kDouble);
  const auto r = env.reward(obs, torch::tensor({{0.5}}, torch::kDouble), obs);
  EXPECT_NEAR(r.item<double>(), b.reward, 1e-12);
}

TEST(TimeLimit, TruncatesAndResets) {
  TimeLimit env(std::make_unique<Pendulum>(), 3);
  EXPECT_EQ(env.spec().max_episode_steps, 3);
  env.reset(0);
  EXPECT_FALSE(env.step(std::vector<double>{0.0}).truncated);
  EXPECT_FALSE(env.step(std::vector<double>{0.0}).truncated);
  EXPECT_TRUE(env.step(std::vector<double>{0.0}).truncated);
  EXPECT_EQ(env.elapsed_steps(), 3);
  env.reset();
  EXPECT_EQ(env.elapsed_steps(), 0);
  EXPECT_THROW(TimeLimit(std::make_unique<Pendulum>(), 0), ConfigError);
}

TEST(Registry, KnowsTheClassicTasksAndRejectsOthers) {
  EXPECT_TRUE(is_registered("pendulum"));
  EXPECT_TRUE(is_registered("cartpole_continuous"));
  try {
    make_env("pendulm");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("registered: pendulum, cartpole_continuous"), std::string::npos);
  }
  EnvOptions bad;
  bad.name = "nope";
  EXPECT_THROW(config::validate_all(bad), ConfigError);
}

}  // namespace
}  // namespace cdm::envs

namespace cdm::envs {
namespace {

TEST(ObservationNoise, AddsNoiseOfTheGivenStdAndLeavesTheStateAlone) {
  EnvOptions o;
  o.name = "pendulum";
  auto clean = make_env(o);
  o.observation_noise = {0.1, 0.0, 2.0};
  auto noisy = make_env(o);
  clean->reset(5);
  noisy->reset(5);
  EXPECT_EQ(clean->state(), noisy->state());  // the start state is the inner env's
  std::vector<double> a(3), b(3);
  clean->observe(a.data());
  double sum[3] = {0, 0, 0}, sq[3] = {0, 0, 0};
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    noisy->observe(b.data());
    for (int j = 0; j < 3; ++j) {
      sum[j] += b[j] - a[j];
      sq[j] += (b[j] - a[j]) * (b[j] - a[j]);
    }
  }
  const double want[3] = {0.1, 0.0, 2.0};
  for (int j = 0; j < 3; ++j) {
    EXPECT_NEAR(sum[j] / n, 0.0, 5 * want[j] / std::sqrt(n) + 1e-12) << j;
    EXPECT_NEAR(std::sqrt(sq[j] / n), want[j], 0.03 * want[j] + 1e-12) << j;
  }
  // Steps move the true state identically; only the observations differ.
  const auto sc = clean->step({1.0}), sn = noisy->step({1.0});
  EXPECT_EQ(sc.reward, sn.reward);
  EXPECT_EQ(clean->state(), noisy->state());
  EXPECT_NE(sc.obs, sn.obs);
  // Seeded: the same seed repeats the noise.
  auto again = make_env(o);
  again->reset(5);
  auto first = make_env(o);
  first->reset(5);
  EXPECT_EQ(again->step({0.5}).obs, first->step({0.5}).obs);
  o.observation_noise = {0.1};
  EXPECT_THROW(make_env(o), ConfigError);
  o.observation_noise = {0.1, -1.0, 0.0};
  EXPECT_THROW(make_env(o), ConfigError);
}

}  // namespace
}  // namespace cdm::envs
