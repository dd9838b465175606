// Reacher against ENV_SPEC.md section 4 (Gymnasium Reacher-v4 / v5).

#include "envs/reacher.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "cdm/core/random.h"
#include "envs/registry.h"
#include "tests/support/env_transitions.h"

namespace cdm::envs {
namespace {

EnvOptions v5() {
  EnvOptions o;
  o.version = 5;
  return o;
}

// Fingertip world position of the two-link arm from the joint angles.
std::array<double, 2> fingertip(double q0, double q1) {
  return {0.1 * std::cos(q0) + 0.11 * std::cos(q0 + q1), 0.1 * std::sin(q0) + 0.11 * std::sin(q0 + q1)};
}

TEST(Reacher, CompiledModelMatchesTheReference) {
  Reacher env;
  const mjModel* m = env.model();
  EXPECT_EQ(m->nq, 4);
  EXPECT_EQ(m->nv, 4);
  EXPECT_EQ(m->nu, 2);
  EXPECT_EQ(m->opt.integrator, mjINT_RK4);
  EXPECT_EQ(m->opt.timestep, 0.01);
  EXPECT_EQ(m->opt.gravity[2], -9.81);
  EXPECT_EQ(m->opt.cone, mjCONE_PYRAMIDAL);
  EXPECT_EQ(m->opt.solver, mjSOL_NEWTON);
  EXPECT_EQ(m->opt.iterations, 100);

  // Body tree: name, parent, position in the parent, mass.
  struct Body {
    const char* name;
    int parent;
    double pos[3];
    double mass;
  };
  const Body bodies[] = {{"world", 0, {0, 0, 0}, 0.0},
                         {"body0", 0, {0, 0, 0.01}, 0.035605},
                         {"body1", 1, {0.1, 0, 0}, 0.035605},
                         {"fingertip", 2, {0.11, 0, 0}, 0.004189},
                         {"target", 0, {0.1, -0.1, 0.01}, 0.003054}};
  ASSERT_EQ(m->nbody, 5);
  double total = 0;
  for (int b = 0; b < 5; ++b) {
    EXPECT_STREQ(mj_id2name(m, mjOBJ_BODY, b), bodies[b].name);
    EXPECT_EQ(m->body_parentid[b], bodies[b].parent) << b;
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(m->body_pos[3 * b + k], bodies[b].pos[k]) << b;
    EXPECT_NEAR(m->body_mass[b], bodies[b].mass, 5e-7) << b;
    total += m->body_mass[b];
  }
  EXPECT_NEAR(total, 0.078452, 5e-7);

  // Joints: name, type, axis, limited, range, damping, armature, qpos0.
  struct Joint {
    const char* name;
    int type;
    double axis[3];
    bool limited;
    double lo, hi, damping, armature, qpos0;
  };
  const Joint joints[] = {{"joint0", mjJNT_HINGE, {0, 0, 1}, false, 0, 0, 1, 1, 0},
                          {"joint1", mjJNT_HINGE, {0, 0, 1}, true, -3, 3, 1, 1, 0},
                          {"target_x", mjJNT_SLIDE, {1, 0, 0}, true, -0.27, 0.27, 0, 0, 0.1},
                          {"target_y", mjJNT_SLIDE, {0, 1, 0}, true, -0.27, 0.27, 0, 0, -0.1}};
  ASSERT_EQ(m->njnt, 4);
  for (int j = 0; j < 4; ++j) {
    const auto& e = joints[j];
    EXPECT_STREQ(mj_id2name(m, mjOBJ_JOINT, j), e.name);
    EXPECT_EQ(m->jnt_type[j], e.type) << e.name;
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m->jnt_axis[3 * j + k], e.axis[k]) << e.name;
    EXPECT_EQ(m->jnt_limited[j] != 0, e.limited) << e.name;
    if (e.limited) {
      EXPECT_DOUBLE_EQ(m->jnt_range[2 * j], e.lo) << e.name;
      EXPECT_DOUBLE_EQ(m->jnt_range[2 * j + 1], e.hi) << e.name;
    }
    EXPECT_EQ(m->jnt_stiffness[j], 0.0) << e.name;
    EXPECT_EQ(m->dof_damping[j], e.damping) << e.name;
    EXPECT_EQ(m->dof_armature[j], e.armature) << e.name;
    EXPECT_DOUBLE_EQ(m->qpos0[j], e.qpos0) << e.name;
  }
  for (int a = 0; a < 2; ++a) {
    EXPECT_EQ(m->actuator_trnid[2 * a], a);
    EXPECT_EQ(m->actuator_gear[6 * a], 200.0);
    EXPECT_TRUE(m->actuator_ctrllimited[a]);
    EXPECT_EQ(m->actuator_ctrlrange[2 * a], -1.0);
    EXPECT_EQ(m->actuator_ctrlrange[2 * a + 1], 1.0);
  }
  // Nothing collides; the moving geoms keep the default friction.
  for (int g = 0; g < m->ngeom; ++g) {
    EXPECT_EQ(m->geom_contype[g], 0) << mj_id2name(m, mjOBJ_GEOM, g);
    EXPECT_EQ(m->geom_friction[3 * g], 1.0);
  }
  const int tip = mj_name2id(m, mjOBJ_GEOM, "fingertip");
  EXPECT_EQ(m->geom_size[3 * tip], 0.01);
  EXPECT_EQ(m->geom_size[3 * mj_name2id(m, mjOBJ_GEOM, "target")], 0.009);
}

TEST(Reacher, SpecAndObservationLayout) {
  Reacher env;
  EXPECT_EQ(env.spec().obs_dim, 11);
  EXPECT_EQ(env.spec().act_dim, 2);
  EXPECT_EQ(env.spec().state_dim, 8);
  EXPECT_EQ(env.spec().act_low, (std::vector<double>{-1, -1}));
  EXPECT_EQ(env.spec().act_high, (std::vector<double>{1, 1}));
  EXPECT_DOUBLE_EQ(env.spec().dt, 0.02);
  EXPECT_EQ(env.frame_skip(), 2);
  EXPECT_EQ(make_env("reacher")->spec().max_episode_steps, 50);
  EXPECT_EQ(Reacher(v5()).spec().obs_dim, 10);

  const double q0 = 0.3, q1 = -0.5, tx = 0.05, ty = 0.12;
  env.set_state({q0, q1, tx, ty, 0.2, -0.1, 0, 0});
  double obs[11];
  env.observe(obs);
  EXPECT_EQ(obs[0], std::cos(q0));
  EXPECT_EQ(obs[1], std::cos(q1));
  EXPECT_EQ(obs[2], std::sin(q0));
  EXPECT_EQ(obs[3], std::sin(q1));
  EXPECT_EQ(obs[4], tx);
  EXPECT_EQ(obs[5], ty);
  EXPECT_EQ(obs[6], 0.2);
  EXPECT_EQ(obs[7], -0.1);
  const auto p = fingertip(q0, q1);
  EXPECT_NEAR(obs[8], p[0] - tx, 1e-12);
  EXPECT_NEAR(obs[9], p[1] - ty, 1e-12);
  EXPECT_EQ(obs[10], 0.0);
  // qpos[2:4] is the target's world position.
  const int target = mj_name2id(env.model(), mjOBJ_BODY, "target");
  EXPECT_NEAR(env.data()->xpos[3 * target], tx, 1e-15);
  EXPECT_NEAR(env.data()->xpos[3 * target + 1], ty, 1e-15);

  Reacher e5(v5());
  e5.set_state({q0, q1, tx, ty, 0.2, -0.1, 0, 0});
  double o5[10];
  e5.observe(o5);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(o5[i], obs[i]) << i;
}

TEST(Reacher, V4RewardUsesTheDistanceBeforeTheStep) {
  Reacher env;
  env.set_state({0, 0, 0.1, -0.1, 0, 0, 0, 0});  // fingertip (0.21, 0), target (0.1, −0.1)
  const auto r = env.step({0.5, -0.3});
  EXPECT_DOUBLE_EQ(env.last_info().reward_dist, -std::sqrt(0.11 * 0.11 + 0.1 * 0.1));
  EXPECT_DOUBLE_EQ(env.last_info().reward_ctrl, -(0.25 + 0.09));
  EXPECT_EQ(r.reward, env.last_info().reward_dist + env.last_info().reward_ctrl);
  EXPECT_FALSE(r.terminated);
  // The next reward's distance is the one in this step's observation.
  const double d = std::sqrt(r.obs[8] * r.obs[8] + r.obs[9] * r.obs[9] + r.obs[10] * r.obs[10]);
  env.step({0, 0});
  EXPECT_EQ(env.last_info().reward_dist, -d);
  EXPECT_EQ(env.last_info().reward_ctrl, 0.0);
}

TEST(Reacher, V5RewardUsesTheDistanceAfterTheStep) {
  Reacher env(v5());
  env.set_state({0, 0, 0.1, -0.1, 0, 0, 0, 0});
  const auto r = env.step({0.5, -0.3});
  ASSERT_EQ(r.obs.size(), 10u);
  const double after = std::sqrt(r.obs[8] * r.obs[8] + r.obs[9] * r.obs[9]);
  EXPECT_EQ(env.last_info().reward_dist, -after);
  EXPECT_GT(std::abs(after - std::sqrt(0.11 * 0.11 + 0.1 * 0.1)), 1e-4);  // the arm moved
  EXPECT_DOUBLE_EQ(env.last_info().reward_ctrl, -0.34);
  EXPECT_EQ(r.reward, env.last_info().reward_dist + env.last_info().reward_ctrl);
}

TEST(Reacher, MuJoCoClampsTheControlButTheCostUsesTheRawAction) {
  Reacher a, b;
  const std::vector<double> s = {0.2, -0.4, 0.05, 0.1, 0.1, 0.2, 0, 0};
  a.set_state(s);
  b.set_state(s);
  const auto ra = a.step({2.0, -3.0});
  const auto rb = b.step({1.0, -1.0});
  EXPECT_EQ(a.state(), b.state());
  EXPECT_EQ(ra.obs, rb.obs);
  EXPECT_EQ(a.last_info().reward_ctrl, -13.0);
  EXPECT_EQ(b.last_info().reward_ctrl, -2.0);
  EXPECT_EQ(a.last_info().reward_dist, b.last_info().reward_dist);
}

TEST(Reacher, PositionsAreReadAsTheLastSubstepLeftThem) {
  Reacher env;
  env.set_state({0, 0, 0.1, -0.1, 0, 0, 0, 0});
  const auto r = env.step({1.0, 1.0});
  const auto s = env.state();
  // Not re-evaluated at the final qpos: off by a fraction of a substep's motion.
  const auto p = fingertip(s[0], s[1]);
  const double err = std::hypot(r.obs[8] - (p[0] - s[2]), r.obs[9] - (p[1] - s[3]));
  EXPECT_GT(err, 1e-9);
  EXPECT_LT(err, 1e-2);
  double vec[3];
  env.tip_to_target(vec);
  EXPECT_EQ(r.obs[8], vec[0]);
  EXPECT_EQ(r.obs[9], vec[1]);
}

TEST(Reacher, TargetStaysPutAndNothingTouches) {
  Reacher env;
  env.reset(9);
  const auto s0 = env.state();
  Rng rng(1);
  for (int t = 0; t < 200; ++t) {
    const auto r = env.step({rng.uniform(-1, 1), rng.uniform(-1, 1)});
    EXPECT_FALSE(r.terminated);
    EXPECT_EQ(env.data()->ncon, 0);
  }
  const auto s = env.state();
  EXPECT_EQ(s[2], s0[2]);
  EXPECT_EQ(s[3], s0[3]);
  EXPECT_EQ(s[6], 0.0);
  EXPECT_EQ(s[7], 0.0);
  // joint1 stays within its ±3 rad limit (up to the soft constraint's give).
  EXPECT_LT(std::abs(s[1]), 3.05);
}

TEST(Reacher, ResetDistributionStaysInItsBounds) {
  Reacher env;
  env.seed(17);
  double obs[11];
  double max_goal = 0, min_x = 1, max_x = -1;
  for (int i = 0; i < 3000; ++i) {
    env.reset_into(obs);
    const auto s = env.state();
    ASSERT_LE(std::abs(s[0]), 0.1);
    ASSERT_LE(std::abs(s[1]), 0.1);
    const double g = std::hypot(s[2], s[3]);
    ASSERT_LT(g, 0.2);
    ASSERT_LE(std::abs(s[4]), 0.005);
    ASSERT_LE(std::abs(s[5]), 0.005);
    ASSERT_EQ(s[6], 0.0);
    ASSERT_EQ(s[7], 0.0);
    ASSERT_EQ(obs[4], s[2]);
    max_goal = std::max(max_goal, g);
    min_x = std::min(min_x, s[2]);
    max_x = std::max(max_x, s[2]);
  }
  EXPECT_GT(max_goal, 0.19);  // the whole disk is covered
  EXPECT_LT(min_x, -0.18);
  EXPECT_GT(max_x, 0.18);

  EnvOptions nominal;
  nominal.reset_noise = 0;
  Reacher quiet(nominal);
  quiet.seed(3);
  quiet.reset_into(obs);
  const auto a = quiet.state();
  quiet.reset_into(obs);
  const auto b = quiet.state();
  for (int i : {0, 1, 4, 5, 6, 7}) {
    EXPECT_EQ(a[i], 0.0) << i;
    EXPECT_EQ(b[i], 0.0) << i;
  }
  EXPECT_NE(a[2], b[2]);  // the goal is still sampled
}

TEST(Reacher, BatchedRewardEqualsStep) {
  for (int version : {4, 5}) {
    EnvOptions o;
    o.version = version;
    Reacher env(o);
    const auto t = test::collect_transitions(env, 2000, 21, 50, 1.5);
    EXPECT_TRUE(torch::equal(env.reward(t.obs, t.act, t.next_obs), t.reward)) << "v" << version;
    EXPECT_FALSE(env.terminated(t.next_obs).any().item<bool>());
    EXPECT_FALSE(t.terminated.any().item<bool>());
  }
}

}  // namespace
}  // namespace cdm::envs
