// The optional constraint of every environment (env.cost): the cost signal, its thresholds, and the
// error for an environment without one.

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "envs/registry.h"
#include "envs/wrappers.h"
#include "tests/support/error_of.h"

using namespace cdm;
using namespace cdm::envs;
using ::testing::HasSubstr;

namespace {

EnvOptions with_cost(const std::string& name, double threshold = 0.0) {
  EnvOptions o;
  o.name = name;
  o.cost = true;
  o.cost_threshold = threshold;
  return o;
}

// A task without a constraint.
class Unconstrained : public Env {
 public:
  const EnvSpec& spec() const override { return spec_; }
  void seed(uint64_t) override {}
  void reset_into(double* obs) override { obs[0] = 0; }
  StepInfo step_into(const double*, double* obs) override {
    obs[0] = 0;
    return {};
  }
  void observe(double* obs) const override { obs[0] = 0; }
  std::vector<double> state() const override { return {0}; }
  void set_state(const std::vector<double>&) override {}
  torch::Tensor reward(const torch::Tensor& o, const torch::Tensor&, const torch::Tensor&) const override {
    return torch::zeros({o.size(0)});
  }
  torch::Tensor terminated(const torch::Tensor& o) const override { return torch::zeros({o.size(0)}, torch::kBool); }
  int elapsed_steps() const override { return 0; }
  void snapshot(ByteWriter&) const override {}
  void restore(ByteReader&) override {}

 private:
  EnvSpec spec_{"unconstrained", 1, 1, 1, {-1}, {1}, 10, 0.1};
};

}  // namespace

TEST(CostSignal, PendulumCostsAStepAboveTheSpeedThreshold) {
  for (double threshold : {0.0, 9.0}) {
    auto env = make_env(with_cost("pendulum", threshold));
    env->reset(1);
    env->set_state({0.0, 5.0});  // upright, 5 rad/s: above the default 4, below 9
    const auto r = env->step({0.0});
    EXPECT_EQ(r.cost, threshold == 0.0 ? 1.0 : 0.0) << threshold;
    env->set_state({0.0, 1.0});
    EXPECT_EQ(env->step({0.0}).cost, 0.0);
  }
  // Off by default: no cost whatever the state.
  auto plain = make_env("pendulum");
  plain->reset(1);
  plain->set_state({0.0, 7.0});
  EXPECT_EQ(plain->step({0.0}).cost, 0.0);
}

TEST(CostSignal, CartpoleCostsACartOutsideTheMiddle) {
  auto env = make_env(with_cost("cartpole_continuous"));
  env->reset(1);
  env->set_state({1.5, 0.0, 0.0, 0.0});
  EXPECT_EQ(env->step({0.0}).cost, 1.0);
  env->set_state({0.2, 0.0, 0.0, 0.0});
  EXPECT_EQ(env->step({0.0}).cost, 0.0);
  EXPECT_EQ(env->constraint().threshold, 1.0);
}

TEST(CostSignal, MujocoVelocityTasksUseSafetyGymnasiumsThresholds) {
  EXPECT_DOUBLE_EQ(make_env("half_cheetah")->constraint().threshold, 3.2096);
  EXPECT_DOUBLE_EQ(make_env("walker2d")->constraint().threshold, 2.3415);
  // HalfCheetah's cost follows its forward velocity (x_after − x_before)/dt.
  auto env = make_env(with_cost("half_cheetah", 0.5));
  env->reset(3);
  auto s = env->state();
  s[9] = 4.0;  // qvel[0]: forward speed
  env->set_state(s);
  const auto r = env->step(std::vector<double>(6, 0.0));
  EXPECT_GT(env->constraint_value(), 0.5);
  EXPECT_EQ(r.cost, 1.0);
  auto reacher = make_env(with_cost("reacher"));
  reacher->reset(2);
  EXPECT_EQ(reacher->step({0.0, 0.0}).cost, 0.0);  // at rest
}

TEST(CostSignal, AnEnvironmentWithoutAConstraintIsAConfigErrorNamingTheKey) {
  register_env({"unconstrained_test_env", "a task without a constraint", [](const EnvOptions&) {
                  return std::make_unique<Unconstrained>();
                }});
  auto o = with_cost("unconstrained_test_env");
  const auto msg = test::error_of([&] { o.validate(); });
  EXPECT_THAT(msg, HasSubstr("env.cost"));
  EXPECT_THAT(msg, HasSubstr("defines no constraint"));
  o.cost = false;
  EXPECT_NO_THROW(o.validate());
}
