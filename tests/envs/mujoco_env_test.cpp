// The MuJoCo base: embedded models, error and warning handling, shared models,
// determinism and long random rollouts of every MuJoCo task, the `cdm` commands.

#include "envs/mujoco_env.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "envs/half_cheetah.h"
#include "envs/reacher.h"
#include "envs/registry.h"
#include "envs/walker2d.h"
#include "tests/support/env_transitions.h"
#include "tests/support/run_cli.h"
#include "tests/support/temp_dir.h"

namespace cdm::envs {
namespace {

using ::testing::ContainsRegex;
using ::testing::HasSubstr;

// Twenty balls on one free body; the floor contacts need more stack than nstack.
std::string small_stack_xml() {
  std::string geoms;
  for (int i = 0; i < 20; ++i) geoms += fmt::format(R"(<geom type="sphere" size="0.05" pos="{} 0 0"/>)", 0.1 * i);
  return fmt::format(R"(<mujoco><size nstack="200"/><worldbody><geom type="plane" size="5 5 1"/>
      <body pos="0 0 1"><freejoint/>{}</body></worldbody><actuator/></mujoco>)",
                     geoms);
}

// A minimal task over an arbitrary model: observation = qpos, reward 0.
class FreeBodyEnv : public MujocoEnv {
 public:
  explicit FreeBodyEnv(MjModelPtr model) : MujocoEnv(std::move(model), "free_body", 5, 7, 0, EnvOptions{}) {}
  StepInfo step_into(const double* action, double* obs) override {
    do_simulation(action);
    ++steps_;
    observe(obs);
    return {};
  }
  void observe(double* obs) const override { std::copy(data()->qpos, data()->qpos + 7, obs); }
  torch::Tensor reward(const torch::Tensor& obs, const torch::Tensor&, const torch::Tensor&) const override {
    return torch::zeros({obs.size(0)}, obs.options());
  }
  torch::Tensor terminated(const torch::Tensor& obs) const override {
    return torch::zeros({obs.size(0)}, obs.options().dtype(torch::kBool));
  }

 private:
  void reset_model() override {}
};

std::vector<double> free_body_state(double z, double vz) {
  return {0, 0, z, 1, 0, 0, 0, 0, 0, vz, 0, 0, 0};
}

TEST(MujocoModels, EmbeddedModelsCompileWithoutWarnings) {
  const std::vector<std::string> expected = {"half_cheetah", "reacher", "walker2d", "walker2d_v5"};
  EXPECT_EQ(embedded_model_names(), expected);
  for (const auto& name : expected) {
    const std::string& xml = embedded_model_xml(name);
    EXPECT_THAT(xml, HasSubstr("<mujoco model=")) << name;
    std::string warning = "unset";
    const auto m = compile_mjcf(xml, name, &warning);
    ASSERT_TRUE(m) << name;
    EXPECT_EQ(warning, "") << name;
  }
}

TEST(MujocoModels, FindsTheTaskThroughWrappers) {
  const auto env = make_env("half_cheetah");
  const MujocoEnv* task = find_mujoco_env(*env);
  ASSERT_NE(task, nullptr);
  EXPECT_EQ(task->model(), embedded_model("half_cheetah").get());
  EXPECT_EQ(find_mujoco_env(*make_env("pendulum")), nullptr);
}

TEST(MujocoModels, OneCompiledModelIsSharedByAllInstances) {
  EXPECT_EQ(embedded_model("reacher").get(), embedded_model("reacher").get());
  Reacher a, b;
  EXPECT_EQ(a.model(), b.model());
  EXPECT_NE(a.data(), b.data());
  EnvOptions v5;
  v5.version = 5;
  Walker2d w4, w5(v5);
  EXPECT_NE(w4.model(), w5.model());
  EXPECT_EQ(w4.model(), embedded_model("walker2d").get());
  EXPECT_EQ(w5.model(), embedded_model("walker2d_v5").get());
}

TEST(MujocoModels, MalformedModelsGiveMuJoCosMessage) {
  try {
    compile_mjcf(R"(<mujoco><worldbody><geom type="nosuch"/></worldbody></mujoco>)", "bad_keyword");
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad_keyword"));
    EXPECT_THAT(e.what(), HasSubstr("invalid keyword: 'nosuch'"));
  }
  try {
    compile_mjcf("<mujoco><worldbody>", "unclosed");
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("XML parse error"));
  }
  try {
    compile_mjcf(R"(<mujoco><worldbody><body><joint type="hinge"/></body></worldbody></mujoco>)", "massless");
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("mass and inertia of moving bodies must be larger than mjMINVAL"));
  }
  EXPECT_THROW(compile_mjcf("", "empty"), Error);
  EXPECT_THROW(embedded_model("nosuch"), Error);
}

TEST(MujocoErrors, EngineErrorBecomesAnExceptionAndTheEnvRecovers) {
  FreeBodyEnv env(compile_mjcf(small_stack_xml(), "small_stack"));
  // Resting in the floor: twenty contacts overflow the 200-value stack.
  try {
    env.set_state(free_body_state(0.0, 0.0));
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("MuJoCo error"));
    EXPECT_THAT(e.what(), HasSubstr("Stack overflow"));
  }
  // High above the floor there is no contact.
  env.set_state(free_body_state(1.0, 0.0));
  double obs[7];
  env.step_into(nullptr, obs);
  EXPECT_LT(obs[2], 1.0);
  // Falling into the floor during a step: no contact at the first substep, twenty
  // at the second.
  env.set_state(free_body_state(0.06, -10.0));
  EXPECT_THROW(env.step_into(nullptr, obs), Error);
  env.set_state(free_body_state(1.0, 0.0));
  env.step_into(nullptr, obs);
  EXPECT_EQ(mj_warning_count(env.data()), 0);
}

TEST(MujocoErrors, WarningBecomesAnExceptionWithMuJoCosText) {
  Walker2d env;
  env.reset(0);
  auto s = env.state();
  s[9] = 1e11;  // qvel[0] beyond MuJoCo's mjMAXVAL
  env.set_state(s);
  try {
    env.step(std::vector<double>(6, 0.0));
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("walker2d step 1: MuJoCo warning: Nan, Inf or huge value in QVEL at DOF 0"));
  }
  // A reset clears the fault; stepping works again.
  env.reset(0);
  const auto r = env.step(std::vector<double>(6, 0.0));
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(mj_warning_count(env.data()), 0);
}

TEST(MujocoErrors, BadStateAndActionInputAreInputErrors) {
  HalfCheetah env;
  env.reset(0);
  const auto before = env.state();
  try {
    env.set_state(std::vector<double>(17, 0.0));
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("half_cheetah: state has 17 values, expected 18"));
  }
  auto s = before;
  s[4] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(env.set_state(s), InputError);
  s[4] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(env.set_state(s), InputError);
  EXPECT_EQ(env.state(), before);  // a rejected state changes nothing

  std::vector<double> a(6, 0.1);
  a[2] = std::numeric_limits<double>::quiet_NaN();
  try {
    env.step(a);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("action value nan (index 2) is not finite"));
  }
  EXPECT_EQ(env.state(), before);
  EXPECT_THROW(env.step(std::vector<double>(5, 0.0)), InputError);
}

TEST(MujocoErrors, UnsupportedVersionIsAConfigError) {
  EnvOptions o;
  o.version = 3;
  EXPECT_THROW(Reacher{o}, ConfigError);
  EXPECT_THROW(Walker2d{o}, ConfigError);
}

struct TaskCase {
  std::string name;
  int version;
};

std::string case_name(const ::testing::TestParamInfo<TaskCase>& info) {
  return fmt::format("{}_v{}", info.param.name, info.param.version);
}

class MujocoTask : public ::testing::TestWithParam<TaskCase> {
 protected:
  EnvOptions options() const {
    EnvOptions o;
    o.name = GetParam().name;
    o.version = GetParam().version;
    return o;
  }
  std::unique_ptr<Env> make() const { return make_env(options()); }
};

TEST_P(MujocoTask, TwoInstancesWithTheSameSeedAndActionsAreBitwiseEqual) {
  auto a = make(), b = make();
  const auto& spec = a->spec();
  const auto oa = a->reset(123), ob = b->reset(123);
  EXPECT_EQ(oa, ob);
  EXPECT_EQ(a->state(), b->state());
  Rng rng(5);
  for (int t = 0; t < 300; ++t) {
    std::vector<double> act(static_cast<size_t>(spec.act_dim));
    for (int j = 0; j < spec.act_dim; ++j) act[j] = rng.uniform(-1.2, 1.2);
    const auto ra = a->step(act), rb = b->step(act);
    ASSERT_EQ(a->state(), b->state()) << "step " << t;
    ASSERT_EQ(ra.obs, rb.obs);
    ASSERT_EQ(ra.reward, rb.reward);
    ASSERT_EQ(ra.terminated, rb.terminated);
    if (ra.terminated || ra.truncated) {
      a->reset();
      b->reset();
    }
  }
  // A different seed gives a different start.
  EXPECT_NE(a->reset(124), b->reset(123));
}

TEST_P(MujocoTask, TenThousandRandomStepsRaiseNoMuJoCoWarning) {
  auto env = make();
  const auto& spec = env->spec();
  const MujocoEnv* task = find_mujoco_env(*env);
  ASSERT_NE(task, nullptr);
  Rng rng(11);
  std::vector<double> obs(static_cast<size_t>(spec.obs_dim)), act(static_cast<size_t>(spec.act_dim));
  env->seed(3);
  env->reset_into(obs.data());
  int episodes = 1, warnings = 0;
  for (int t = 0; t < 10000; ++t) {
    for (int j = 0; j < spec.act_dim; ++j) act[j] = rng.uniform(spec.act_low[j], spec.act_high[j]);
    const auto info = env->step_into(act.data(), obs.data());  // a warning would throw
    warnings += mj_warning_count(task->data());
    for (double v : obs) ASSERT_TRUE(std::isfinite(v));
    if (info.terminated || info.truncated) {
      env->reset_into(obs.data());
      ++episodes;
    }
  }
  EXPECT_EQ(warnings, 0);
  EXPECT_GE(episodes, 10);
}

TEST_P(MujocoTask, SetStateRoundTripsAndStepsFromTheGivenState) {
  auto a = make(), b = make();
  a->reset(1);
  const std::vector<double> act(static_cast<size_t>(a->spec().act_dim), 0.3);
  for (int t = 0; t < 5; ++t) a->step(act);
  const auto s = a->state();
  ASSERT_EQ(s.size(), static_cast<size_t>(a->spec().state_dim));
  b->reset(99);
  b->set_state(s);
  EXPECT_EQ(b->state(), s);
  std::vector<double> oa(static_cast<size_t>(a->spec().obs_dim)), ob(oa.size());
  a->observe(oa.data());
  b->observe(ob.data());
  // The observation after set_state comes from mj_forward's kinematics, which can
  // differ from the substep-stale positions a step leaves (Reacher's xpos) in the
  // last bits only.
  for (size_t i = 0; i < oa.size(); ++i) EXPECT_NEAR(oa[i], ob[i], 1e-4) << i;
  const auto ra = a->step(act), rb = b->step(act);
  for (size_t i = 0; i < s.size(); ++i) EXPECT_NEAR(a->state()[i], b->state()[i], 1e-9) << i;
}

TEST_P(MujocoTask, BatchedRewardInFloat32FollowsFloat64) {
  auto env = make();
  const auto t = test::collect_transitions(*env, 400, 8, 100);
  const auto r64 = env->reward(t.obs, t.act, t.next_obs);
  const auto r32 = env->reward(t.obs.to(torch::kFloat), t.act.to(torch::kFloat), t.next_obs.to(torch::kFloat));
  EXPECT_EQ(r32.scalar_type(), torch::kFloat);
  EXPECT_EQ(r64.scalar_type(), torch::kDouble);
  ASSERT_EQ(r32.sizes(), r64.sizes());
  EXPECT_LT((r32.to(torch::kDouble) - r64).abs().max().item<double>(), 1e-4);
  const auto d32 = env->terminated(t.next_obs.to(torch::kFloat));
  EXPECT_EQ(d32.scalar_type(), torch::kBool);
  EXPECT_TRUE(torch::equal(env->terminated(t.next_obs), t.terminated));
}

INSTANTIATE_TEST_SUITE_P(All, MujocoTask,
                         ::testing::Values(TaskCase{"reacher", 4}, TaskCase{"reacher", 5},
                                           TaskCase{"half_cheetah", 4}, TaskCase{"half_cheetah", 5},
                                           TaskCase{"walker2d", 4}, TaskCase{"walker2d", 5}),
                         case_name);

TEST(MujocoCli, EnvsListsTheMujocoTasks) {
  const auto r = test::run_cli({"envs"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, ContainsRegex("reacher +11 +2 +8 +50  \\[-1, 1\\]"));
  EXPECT_THAT(r.out, ContainsRegex("half_cheetah +17 +6 +18 +1000  \\[-1, 1\\]"));
  EXPECT_THAT(r.out, ContainsRegex("walker2d +17 +6 +18 +1000  \\[-1, 1\\]"));
}

// The action rows `cdm rollout --random N --seed S` uses.
std::vector<std::vector<double>> rollout_actions(const EnvSpec& spec, int n, uint64_t seed) {
  Rng rng(derive_seed(seed, 7));
  std::vector<std::vector<double>> rows(static_cast<size_t>(n));
  for (auto& row : rows) {
    row.resize(static_cast<size_t>(spec.act_dim));
    for (int j = 0; j < spec.act_dim; ++j) row[j] = rng.uniform(spec.act_low[j], spec.act_high[j]);
  }
  return rows;
}

std::string state_row(int t, const StepResult& r, const std::vector<double>& s) {
  std::string row = fmt::format("{},{},{},{}", t, r.reward, r.terminated ? 1 : 0, r.truncated ? 1 : 0);
  for (double v : s) row += fmt::format(",{}", v);
  return row;
}

TEST(MujocoCli, RolloutRandomMatchesTheEnvironment) {
  const auto r = test::run_cli({"rollout", "--env", "walker2d", "--random", "5", "--seed", "0"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto env = make_env("walker2d");
  env->reset(0);
  std::string expected = "t,reward,terminated,truncated";
  for (int i = 0; i < 18; ++i) expected += fmt::format(",s{}", i);
  expected += "\n";
  const auto actions = rollout_actions(env->spec(), 5, 0);
  for (int t = 0; t < 5; ++t) {
    const auto step = env->step(actions[t]);
    expected += state_row(t, step, env->state()) + "\n";
  }
  EXPECT_EQ(r.out, expected);
}

TEST(MujocoCli, RolloutInitStateTakesQposThenQvel) {
  // qpos (9) then qvel (9): the walker at 1.5 m, moving forward at 1 m/s.
  const std::vector<double> init = {0.0, 1.5, 0.1, -0.2, -0.3, 0.1, -0.1, -0.2, 0.05,
                                    1.0, 0.0, 0.0, 0.0,  0.0,  0.0, 0.0,  0.0,  0.0};
  std::string arg;
  for (double v : init) arg += (arg.empty() ? "" : ",") + fmt::format("{}", v);
  const auto r = test::run_cli({"rollout", "--env", "walker2d", "--random", "3", "--seed", "4", "--init-state", arg});
  ASSERT_EQ(r.code, 0) << r.err;
  auto env = make_env("walker2d");
  env->reset(4);
  env->set_state(init);
  std::string expected;
  const auto actions = rollout_actions(env->spec(), 3, 4);
  for (int t = 0; t < 3; ++t) {
    const auto step = env->step(actions[t]);
    expected += state_row(t, step, env->state()) + "\n";
  }
  EXPECT_THAT(r.out, HasSubstr(expected));

  const auto bad = test::run_cli({"rollout", "--env", "walker2d", "--random", "3", "--init-state", "0,1.25,0"});
  EXPECT_NE(bad.code, 0);
  EXPECT_THAT(bad.err, HasSubstr("3 values given, walker2d needs 18 (qpos (9 values) then qvel (9 values))"));
}

TEST(MujocoCli, RolloutResetNoiseZeroStartsAtQpos0) {
  test::TempDir dir;
  const auto actions = dir.write("a.csv", "0.1,0.2\n-0.3,0.4\n");
  // The arm starts at rest at qpos0 for every seed; only the sampled target differs,
  // and it does not influence the arm.
  const auto a = test::run_cli({"rollout", "--env", "reacher", "--actions", actions, "--reset-noise", "0", "--seed", "1"});
  const auto b = test::run_cli({"rollout", "--env", "reacher", "--actions", actions, "--reset-noise", "0", "--seed", "2"});
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  Reacher env;
  env.set_state({0, 0, 0.1, -0.1, 0, 0, 0, 0});
  env.step({0.1, 0.2});
  const auto s = env.state();
  EXPECT_THAT(a.out, HasSubstr(fmt::format(",{},{},", s[0], s[1])));
  EXPECT_THAT(b.out, HasSubstr(fmt::format(",{},{},", s[0], s[1])));
  EXPECT_NE(a.out, b.out);  // different targets
}

}  // namespace
}  // namespace cdm::envs
