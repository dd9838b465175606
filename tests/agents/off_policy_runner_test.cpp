// The off-policy runner's episode bookkeeping, on an environment registered by the test: a
// terminating step is stored as terminal, a time-limit truncation as not terminal.

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/agents/off_policy_runner.h"
#include "envs/registry.h"
#include "experiments/algorithms.h"

using namespace cdm;

namespace {

// obs = (t); reward 1 per step; the episode terminates on its third step.
class Countdown : public envs::Env {
 public:
  Countdown() {
    spec_.name = "countdown";
    spec_.obs_dim = 1;
    spec_.act_dim = 1;
    spec_.state_dim = 1;
    spec_.act_low = {-1.0};
    spec_.act_high = {1.0};
  }
  const envs::EnvSpec& spec() const override { return spec_; }
  void seed(uint64_t) override {}
  void reset_into(double* obs) override {
    t_ = 0;
    obs[0] = 0.0;
  }
  envs::StepInfo step_into(const double*, double* obs) override {
    ++t_;
    obs[0] = t_;
    return {1.0, t_ >= 3, false};
  }
  void observe(double* obs) const override { obs[0] = t_; }
  std::vector<double> state() const override { return {static_cast<double>(t_)}; }
  void set_state(const std::vector<double>& s) override { t_ = static_cast<int>(s.at(0)); }
  torch::Tensor reward(const torch::Tensor& o, const torch::Tensor&, const torch::Tensor&) const override {
    return torch::ones({o.size(0)});
  }
  torch::Tensor terminated(const torch::Tensor& n) const override { return n.select(1, 0) >= 3; }
  int elapsed_steps() const override { return t_; }
  void snapshot(ByteWriter& out) const override { out.put(t_); }
  void restore(ByteReader& in) override { t_ = in.get<int>(); }

 private:
  envs::EnvSpec spec_;
  int t_ = 0;
};

agents::RunConfig countdown_config(int max_episode_steps) {
  if (!envs::is_registered("countdown")) {
    envs::register_env({"countdown", "terminates on its third step",
                        [](const envs::EnvOptions&) { return std::make_unique<Countdown>(); }});
  }
  auto c = experiments::make_run_config("sac");
  c.env.name = "countdown";
  c.env.max_episode_steps = max_episode_steps;
  c.steps = 12;
  return c;
}

std::vector<float> column(const torch::Tensor& t) {
  const auto c = t.contiguous();
  return {c.data_ptr<float>(), c.data_ptr<float>() + c.numel()};
}

}  // namespace

TEST(OffPolicyRunner, ATerminatingStepIsStoredAsTerminal) {
  agents::OffPolicySchedule schedule;
  schedule.warmup_steps = 100;
  schedule.iteration_steps = 6;
  agents::OffPolicyRunner runner(countdown_config(0), schedule);
  int calls = 0;
  runner.collect_iteration([](const double*, double*) { FAIL() << "no policy during the warm-up"; }, 4,
                           [&] { ++calls; });
  EXPECT_EQ(runner.env_steps(), 6);
  EXPECT_EQ(calls, 3);  // after the 4th, 5th and 6th step
  const auto stored = runner.replay().stored();
  EXPECT_EQ(column(stored.terminated), (std::vector<float>{0, 0, 1, 0, 0, 1}));
  EXPECT_EQ(column(stored.obs), (std::vector<float>{0, 1, 2, 0, 1, 2}));  // a reset after each end
  EXPECT_EQ(runner.take_train_return(), 3.0);
  EXPECT_TRUE(std::isnan(runner.take_train_return()));  // taken
}

TEST(OffPolicyRunner, ATimeLimitTruncationIsStoredAsNotTerminal) {
  agents::OffPolicySchedule schedule;
  schedule.warmup_steps = 0;
  schedule.iteration_steps = 100;  // stops at the run's 12 steps
  agents::OffPolicyRunner runner(countdown_config(2), schedule);
  int policy_calls = 0;
  runner.collect_iteration([&](const double*, double* a) { a[0] = 0.5, ++policy_calls; }, 0, {});
  EXPECT_EQ(runner.env_steps(), 12);
  EXPECT_EQ(policy_calls, 12);
  const auto stored = runner.replay().stored();
  EXPECT_EQ(column(stored.terminated), std::vector<float>(12, 0.0f));
  EXPECT_EQ(column(stored.next_obs), (std::vector<float>{1, 2, 1, 2, 1, 2, 1, 2, 1, 2, 1, 2}));
  EXPECT_EQ(column(stored.act), std::vector<float>(12, 0.5f));
  EXPECT_EQ(runner.take_train_return(), 2.0);
}

TEST(OffPolicyRunner, ANonFiniteActionStopsCollectionNamingTheStep) {
  agents::OffPolicySchedule schedule;
  schedule.warmup_steps = 2;
  agents::OffPolicyRunner runner(countdown_config(0), schedule);
  const auto policy = [](const double*, double* a) { a[0] = std::nan(""); };
  runner.collect_step(policy);
  runner.collect_step(policy);  // warm-up: uniform actions
  try {
    runner.collect_step(policy);
    FAIL() << "a NaN action was stored";
  } catch (const agents::DivergenceError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("action is not finite"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("env step 3"));
  }
  EXPECT_EQ(runner.replay().size(), 2);
}

TEST(OffPolicyRunner, EvaluationAndChecksNameWhatFailed) {
  agents::OffPolicySchedule schedule;
  agents::OffPolicyRunner runner(countdown_config(0), schedule);
  const auto r = runner.evaluate([](const double*, double* a) { a[0] = 0.0; }, 3, 1);
  EXPECT_EQ(r.returns, (std::vector<double>{3, 3, 3}));
  EXPECT_EQ(r.std, 0.0);
  EXPECT_THROW(runner.evaluate([](const double*, double* a) { a[0] = 0.0; }, 0, 1), Error);
  try {
    runner.check_finite("q_loss", std::nan(""));
    FAIL();
  } catch (const agents::DivergenceError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("q_loss is not finite"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("iteration 1"));
  }
}
