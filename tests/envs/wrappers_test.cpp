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
