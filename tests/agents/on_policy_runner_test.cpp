// The on-policy runner: batched rollouts over several environments, episode ends kept apart,
// the final observation of a truncated episode, step counting, normalisation and evaluation.

#include <cmath>

#include <gtest/gtest.h>

#include "cdm/agents/on_policy_runner.h"
#include "experiments/algorithms.h"

using namespace cdm;

namespace {

agents::RunConfig run_config(const std::string& env, int64_t steps) {
  auto c = experiments::make_run_config("ppo");
  c.env.name = env;
  c.steps = steps;
  c.device = "cpu";
  return c;
}

agents::OnPolicySchedule schedule(int64_t rollout, int envs, bool normalize) {
  agents::OnPolicySchedule s;
  s.rollout_steps = rollout;
  s.num_envs = envs;
  s.normalize_obs = normalize;
  s.normalize_reward = normalize;
  return s;
}

// Zero actions with log-density 0.
agents::OnPolicyRunner::SamplingPolicy zero_policy(int64_t m) {
  return [m](const torch::Tensor& obs) {
    return std::make_pair(torch::zeros({obs.size(0), m}), torch::zeros({obs.size(0)}));
  };
}

}  // namespace

TEST(OnPolicyRunner, CollectsBatchedRolloutsWithTruncationsApartFromTerminations) {
  agents::OnPolicyRunner runner(run_config("pendulum", 1000), schedule(500, 2, false), 0.99, torch::kCPU);
  const auto r = runner.collect(zero_policy(1));
  EXPECT_EQ(r.obs.sizes(), (std::vector<int64_t>{250, 2, 3}));
  EXPECT_EQ(r.actions.sizes(), (std::vector<int64_t>{250, 2, 1}));
  EXPECT_EQ(runner.env_steps(), 500);
  // Pendulum's 200-step limit: the episode ends (truncated, not terminated) at t = 199.
  EXPECT_EQ(r.episode_end.sum().item<double>(), 2.0);
  EXPECT_EQ(r.episode_end[199][0].item<double>(), 1.0);
  EXPECT_EQ(r.terminated.sum().item<double>(), 0.0);
  // next_obs of the truncated step is the episode's final observation, not the next episode's first.
  EXPECT_TRUE(torch::equal(r.next_obs[198], r.obs[199]));
  EXPECT_FALSE(torch::equal(r.next_obs[199], r.obs[200]));
  // Both environments have their own streams.
  EXPECT_FALSE(torch::equal(r.obs[0][0], r.obs[0][1]));
  // Unnormalised rewards are Pendulum's (≤ 0); the training return is the finished episodes'.
  EXPECT_LE(r.rewards.max().item<double>(), 0.0);
  const auto episodes = runner.take_train_episodes();
  EXPECT_LT(episodes.mean_return, -100.0);
  EXPECT_EQ(episodes.mean_cost, 0.0);  // no env.cost
  EXPECT_EQ(episodes.count, 2);
  EXPECT_EQ(episodes.mean_length, 200.0);
  const auto taken = runner.take_train_episodes();
  EXPECT_TRUE(std::isnan(taken.mean_return));
  EXPECT_TRUE(std::isnan(taken.mean_length));
  EXPECT_EQ(taken.count, 0);
}

TEST(OnPolicyRunner, StopsAtTheRunsStepsAndMarksTerminations) {
  agents::OnPolicyRunner runner(run_config("cartpole_continuous", 300), schedule(200, 1, true), 0.99, torch::kCPU);
  const auto a = runner.collect(zero_policy(1));
  EXPECT_EQ(a.steps(), 200);
  // Zero force: the pole falls within the first rollout, a termination.
  EXPECT_GE(a.terminated.sum().item<double>(), 1.0);
  EXPECT_TRUE(torch::equal(a.terminated.gt(0), a.terminated.gt(0).logical_and(a.episode_end.gt(0))));
  const auto b = runner.collect(zero_policy(1));
  EXPECT_EQ(b.steps(), 100);  // the last rollout is cut at the run's 300 steps
  EXPECT_EQ(runner.env_steps(), 300);
  // Normalised observations are clipped and centred by the running statistics.
  EXPECT_LE(a.obs.abs().max().item<double>(), 10.0);
  EXPECT_GT(runner.obs_normalizer().count(), 0.0);
}

TEST(OnPolicyRunner, EvaluatesWithClippedMappedActionsAndChangesNoState) {
  agents::OnPolicyRunner runner(run_config("pendulum", 1000), schedule(100, 1, true), 0.99, torch::kCPU);
  runner.collect(zero_policy(1));
  const double count = runner.obs_normalizer().count();
  // A policy far outside [−1, 1] is clipped to the box.
  const auto big = runner.evaluate([](const torch::Tensor& o) { return torch::full({o.size(0), 1}, 50.0); }, 1, 3);
  const auto one = runner.evaluate([](const torch::Tensor& o) { return torch::full({o.size(0), 1}, 1.0); }, 1, 3);
  EXPECT_EQ(big.mean, one.mean);
  EXPECT_EQ(runner.obs_normalizer().count(), count);
  EXPECT_EQ(runner.env_steps(), 100);
}

TEST(OnPolicyRunner, ANonFiniteActionIsADivergenceErrorNamingTheStep) {
  agents::OnPolicyRunner runner(run_config("pendulum", 1000), schedule(100, 1, false), 0.99, torch::kCPU);
  auto nan_policy = [](const torch::Tensor& obs) {
    return std::make_pair(torch::full({obs.size(0), 1}, std::nan("")), torch::zeros({obs.size(0)}));
  };
  try {
    runner.collect(nan_policy);
    FAIL() << "no error";
  } catch (const agents::DivergenceError& e) {
    EXPECT_NE(std::string(e.what()).find("env step 1"), std::string::npos) << e.what();
  }
}
