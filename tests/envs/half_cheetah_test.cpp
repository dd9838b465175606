// HalfCheetah against ENV_SPEC.md section 5 (Gymnasium HalfCheetah-v4 = v5).

#include "envs/half_cheetah.h"

#include <cmath>
#include <iostream>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "cdm/core/random.h"
#include "envs/registry.h"
#include "tests/support/env_transitions.h"

namespace cdm::envs {
namespace {

TEST(HalfCheetah, CompiledModelMatchesTheReference) {
  HalfCheetah env;
  const mjModel* m = env.model();
  EXPECT_EQ(m->nq, 9);
  EXPECT_EQ(m->nv, 9);
  EXPECT_EQ(m->nu, 6);
  EXPECT_EQ(m->ngeom, 9);
  EXPECT_EQ(m->opt.integrator, mjINT_EULER);
  EXPECT_EQ(m->opt.timestep, 0.01);
  EXPECT_EQ(m->opt.gravity[2], -9.81);
  EXPECT_EQ(m->nstack, 300000);
  EXPECT_EQ(m->nuser_geom, 1);

  struct Body {
    const char* name;
    int parent;
    double pos[3];
    double mass;
  };
  const Body bodies[] = {{"world", 0, {0, 0, 0}, 0.0},          {"torso", 0, {0, 0, 0.7}, 6.250209},
                         {"bthigh", 1, {-0.5, 0, 0}, 1.543515}, {"bshin", 2, {0.16, 0, -0.25}, 1.587448},
                         {"bfoot", 3, {-0.28, 0, -0.14}, 1.095397}, {"fthigh", 1, {0.5, 0, 0}, 1.438075},
                         {"fshin", 5, {-0.14, 0, -0.24}, 1.200837}, {"ffoot", 6, {0.13, 0, -0.18}, 0.884519}};
  ASSERT_EQ(m->nbody, 8);
  double total = 0;
  for (int b = 0; b < 8; ++b) {
    EXPECT_STREQ(mj_id2name(m, mjOBJ_BODY, b), bodies[b].name);
    EXPECT_EQ(m->body_parentid[b], bodies[b].parent) << b;
    for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(m->body_pos[3 * b + k], bodies[b].pos[k]) << b;
    EXPECT_NEAR(m->body_mass[b], bodies[b].mass, 5e-7) << bodies[b].name;
    total += m->body_mass[b];
  }
  EXPECT_NEAR(total, 14.0, 1e-9);
  EXPECT_NEAR(m->body_ipos[3], 0.1524, 1e-4);
  EXPECT_NEAR(m->body_ipos[5], 0.0254, 1e-4);
  EXPECT_NEAR(m->body_inertia[3], 0.897118, 1e-6);
  EXPECT_NEAR(m->body_inertia[4], 0.885655, 1e-6);
  EXPECT_NEAR(m->body_inertia[5], 0.0179609, 1e-7);

  struct Joint {
    const char* name;
    int type;
    double axis[3];
    double lo, hi, stiffness, damping, armature;
  };
  const Joint joints[] = {{"rootx", mjJNT_SLIDE, {1, 0, 0}, 0, 0, 0, 0, 0},
                          {"rootz", mjJNT_SLIDE, {0, 0, 1}, 0, 0, 0, 0, 0},
                          {"rooty", mjJNT_HINGE, {0, 1, 0}, 0, 0, 0, 0, 0},
                          {"bthigh", mjJNT_HINGE, {0, 1, 0}, -0.52, 1.05, 240, 6, 0.1},
                          {"bshin", mjJNT_HINGE, {0, 1, 0}, -0.785, 0.785, 180, 4.5, 0.1},
                          {"bfoot", mjJNT_HINGE, {0, 1, 0}, -0.4, 0.785, 120, 3, 0.1},
                          {"fthigh", mjJNT_HINGE, {0, 1, 0}, -1, 0.7, 180, 4.5, 0.1},
                          {"fshin", mjJNT_HINGE, {0, 1, 0}, -1.2, 0.87, 120, 3, 0.1},
                          {"ffoot", mjJNT_HINGE, {0, 1, 0}, -0.5, 0.5, 60, 1.5, 0.1}};
  ASSERT_EQ(m->njnt, 9);
  for (int j = 0; j < 9; ++j) {
    const auto& e = joints[j];
    EXPECT_STREQ(mj_id2name(m, mjOBJ_JOINT, j), e.name);
    EXPECT_EQ(m->jnt_type[j], e.type) << e.name;
    EXPECT_EQ(m->jnt_qposadr[j], j);
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m->jnt_axis[3 * j + k], e.axis[k]) << e.name;
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m->jnt_pos[3 * j + k], 0.0) << e.name;
    EXPECT_EQ(m->jnt_limited[j] != 0, j >= 3) << e.name;
    if (j >= 3) {
      EXPECT_DOUBLE_EQ(m->jnt_range[2 * j], e.lo) << e.name;
      EXPECT_DOUBLE_EQ(m->jnt_range[2 * j + 1], e.hi) << e.name;
      EXPECT_DOUBLE_EQ(m->jnt_solref[2 * j], 0.02);
      EXPECT_DOUBLE_EQ(m->jnt_solimp[5 * j + 0], 0.0);
      EXPECT_DOUBLE_EQ(m->jnt_solimp[5 * j + 1], 0.8);
      EXPECT_DOUBLE_EQ(m->jnt_solimp[5 * j + 2], 0.03);
    }
    EXPECT_EQ(m->jnt_stiffness[j], e.stiffness) << e.name;
    EXPECT_EQ(m->dof_damping[j], e.damping) << e.name;
    EXPECT_EQ(m->dof_armature[j], e.armature) << e.name;
    EXPECT_EQ(m->qpos0[j], 0.0);
    EXPECT_EQ(m->qpos_spring[j], 0.0);
  }
  const double gears[] = {120, 90, 60, 120, 60, 30};
  for (int a = 0; a < 6; ++a) {
    EXPECT_EQ(m->actuator_trnid[2 * a], 3 + a);
    EXPECT_EQ(m->actuator_gear[6 * a], gears[a]);
    EXPECT_TRUE(m->actuator_ctrllimited[a]);
    EXPECT_EQ(m->actuator_ctrlrange[2 * a], -1.0);
    EXPECT_EQ(m->actuator_ctrlrange[2 * a + 1], 1.0);
  }
  // Capsules of radius 0.046 that touch only the floor; friction 0.4.
  for (int g = 0; g < m->ngeom; ++g) {
    const bool floor = g == 0;
    EXPECT_EQ(m->geom_type[g], floor ? mjGEOM_PLANE : mjGEOM_CAPSULE) << g;
    if (!floor) {
      EXPECT_EQ(m->geom_size[3 * g], 0.046) << g;
    }
    EXPECT_EQ(m->geom_contype[g], 1);
    EXPECT_EQ(m->geom_conaffinity[g], floor ? 1 : 0);
    EXPECT_EQ(m->geom_condim[g], 3);
    EXPECT_EQ(m->geom_friction[3 * g], 0.4);
    EXPECT_EQ(m->geom_solimp[5 * g + 0], 0.0);
    EXPECT_EQ(m->geom_solimp[5 * g + 1], 0.8);
    EXPECT_EQ(m->geom_solimp[5 * g + 2], 0.01);
  }
  const double half_lengths[] = {0.5, 0.15, 0.145, 0.15, 0.094, 0.133, 0.106, 0.07};
  for (int g = 1; g < 9; ++g) EXPECT_DOUBLE_EQ(m->geom_size[3 * g + 1], half_lengths[g - 1]) << g;
}

TEST(HalfCheetah, SpecAndObservationLayout) {
  HalfCheetah env;
  EXPECT_EQ(env.spec().obs_dim, 17);
  EXPECT_EQ(env.spec().act_dim, 6);
  EXPECT_EQ(env.spec().state_dim, 18);
  EXPECT_EQ(env.spec().dt, 0.01 * 5);
  EXPECT_EQ(env.frame_skip(), 5);
  EXPECT_EQ(make_env("half_cheetah")->spec().max_episode_steps, 1000);
  std::vector<double> s(18);
  for (int i = 0; i < 18; ++i) s[i] = 0.01 * (i + 1);
  env.set_state(s);
  double obs[17];
  env.observe(obs);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(obs[i], s[1 + i]) << i;
  for (int i = 0; i < 9; ++i) EXPECT_EQ(obs[8 + i], s[9 + i]) << i;
}

// In free flight (high above the floor, at rest but for rootx's velocity) the body
// keeps its forward velocity, so the forward reward is that velocity.
TEST(HalfCheetah, ForwardRewardInFreeFlightIsTheVelocity) {
  HalfCheetah env;
  std::vector<double> s(18, 0.0);
  s[1] = 2.0;   // rootz: the torso 2.7 m high
  s[9] = 1.5;   // rootx velocity
  env.set_state(s);
  const auto r = env.step(std::vector<double>(6, 0.0));
  EXPECT_EQ(env.data()->ncon, 0);
  EXPECT_NEAR(env.last_info().reward_forward, 1.5, 1e-9);
  EXPECT_EQ(env.last_info().x_velocity, (env.state()[0] - 0.0) / env.spec().dt);
  EXPECT_EQ(env.last_info().x_position, env.state()[0]);
  EXPECT_EQ(env.last_info().reward_ctrl, 0.0);
  EXPECT_EQ(r.reward, env.last_info().reward_forward);
  EXPECT_FALSE(r.terminated);
}

TEST(HalfCheetah, RewardIsForwardMinusControlCost) {
  HalfCheetah env;
  env.reset(2);
  const std::vector<double> a = {0.5, -0.2, 0.1, 1.0, -0.7, 0.3};
  const double x0 = env.state()[0];
  const auto r = env.step(a);
  const double sq = 0.25 + 0.04 + 0.01 + 1.0 + 0.49 + 0.09;
  EXPECT_DOUBLE_EQ(env.last_info().reward_ctrl, -0.1 * sq);
  EXPECT_EQ(env.last_info().x_velocity, (env.state()[0] - x0) / 0.05);
  EXPECT_EQ(r.reward, env.last_info().reward_forward + env.last_info().reward_ctrl);
}

TEST(HalfCheetah, MuJoCoClampsTheControlButTheCostUsesTheRawAction) {
  HalfCheetah a, b;
  a.reset(4);
  b.reset(4);
  const auto ra = a.step(std::vector<double>(6, 3.0));
  const auto rb = b.step(std::vector<double>(6, 1.0));
  EXPECT_EQ(a.state(), b.state());
  EXPECT_DOUBLE_EQ(a.last_info().reward_ctrl, -0.1 * 54.0);
  EXPECT_DOUBLE_EQ(b.last_info().reward_ctrl, -0.1 * 6.0);
  EXPECT_EQ(a.last_info().reward_forward, b.last_info().reward_forward);
}

TEST(HalfCheetah, NeverTerminatesAndTouchesOnlyTheFloor) {
  HalfCheetah env;
  env.reset(5);
  Rng rng(2);
  int contacts = 0;
  for (int t = 0; t < 1000; ++t) {
    std::vector<double> a(6);
    for (double& v : a) v = rng.uniform(-1, 1);
    EXPECT_FALSE(env.step(a).terminated);
    for (int c = 0; c < env.data()->ncon; ++c) {
      const auto& con = env.data()->contact[c];
      EXPECT_TRUE(con.geom1 == 0 || con.geom2 == 0);
      ++contacts;
    }
  }
  EXPECT_GT(contacts, 100);
  const auto t = test::collect_transitions(env, 50, 1, 50);
  EXPECT_FALSE(env.terminated(t.next_obs).any().item<bool>());
}

TEST(HalfCheetah, ResetDistributionStaysInItsBounds) {
  HalfCheetah env;
  env.seed(8);
  double obs[17];
  double sum = 0, sum_sq = 0;
  const int n = 3000;
  for (int i = 0; i < n; ++i) {
    env.reset_into(obs);
    const auto s = env.state();
    for (int k = 0; k < 9; ++k) ASSERT_LE(std::abs(s[k]), 0.1) << k;
    for (int k = 9; k < 18; ++k) {
      sum += s[k];
      sum_sq += s[k] * s[k];
    }
  }
  const double mean = sum / (9.0 * n), sd = std::sqrt(sum_sq / (9.0 * n) - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.005);  // 5 standard errors
  EXPECT_NEAR(sd, 0.1, 0.003);

  EnvOptions nominal;
  nominal.reset_noise = 0;
  HalfCheetah quiet(nominal);
  quiet.reset(1);
  for (double v : quiet.state()) EXPECT_EQ(v, 0.0);
}

TEST(HalfCheetah, Version5IsIdentical) {
  EnvOptions o5;
  o5.version = 5;
  HalfCheetah a, b(o5);
  EXPECT_EQ(a.model(), b.model());
  EXPECT_EQ(a.reset(6), b.reset(6));
  Rng rng(3);
  for (int t = 0; t < 100; ++t) {
    std::vector<double> act(6);
    for (double& v : act) v = rng.uniform(-1, 1);
    const auto ra = a.step(act), rb = b.step(act);
    ASSERT_EQ(ra.obs, rb.obs);
    ASSERT_EQ(ra.reward, rb.reward);
  }
}

// The observation has no rootx position; the batched forward term goes through the
// centre of mass (documented in half_cheetah.h). Its error against step() is
// measured here on random-action episodes from the reset distribution, next to two
// velocity-only estimates.
TEST(HalfCheetah, BatchedRewardApproximatesStepWithAMeasuredError) {
  HalfCheetah env;
  const auto t = test::collect_transitions(env, 5000, 12, 1000);
  const auto est = env.reward(t.obs, t.act, t.next_obs);
  const auto err = (est - t.reward).abs();
  const auto ctrl = 0.1 * (t.act * t.act).sum(1);
  const auto v0 = t.obs.select(1, 8), v1 = t.next_obs.select(1, 8);
  const double next_err = ((v1 - ctrl) - t.reward).abs().mean().item<double>();
  const double torso_err = ((0.4 * v0 + 0.6 * v1 - ctrl) - t.reward).abs().mean().item<double>();
  const double spread = t.reward.std().item<double>();
  const double mean_err = err.mean().item<double>(), max_err = err.max().item<double>();
  const double p99 = err.quantile(0.99).item<double>();
  std::cout << fmt::format(
      "[ measured ] half_cheetah batched forward estimate: mean |err| {:.4g}, p99 {:.4g}, max {:.4g} "
      "(reward std {:.4g}); torso-velocity estimates: 0.4/0.6 mean |err| {:.4g}, next-only {:.4g}\n",
      mean_err, p99, max_err, spread, torso_err, next_err);
  EXPECT_LT(mean_err, 0.07 * spread);
  EXPECT_LT(mean_err, 0.5 * torso_err);
  EXPECT_LT(p99, 0.35 * spread);

  // With no forward motion at all the estimate is the exact control term.
  auto still = torch::zeros({3, 17}, torch::kDouble);
  const auto act = torch::tensor({{1.0, 0.0, 0.0, 0.0, 0.0, 0.0},
                                  {0.5, 0.5, 0.5, 0.5, 0.5, 0.5},
                                  {-2.0, 0.0, 0.0, 0.0, 0.0, 1.0}},
                                 torch::kDouble);
  const auto r = env.reward(still, act, still);
  EXPECT_DOUBLE_EQ(r[0].item<double>(), -0.1);
  EXPECT_DOUBLE_EQ(r[1].item<double>(), -0.15);
  EXPECT_DOUBLE_EQ(r[2].item<double>(), -0.5);
  // A constant velocity is reproduced exactly.
  auto moving = still.clone();
  moving.select(1, 8).fill_(2.0);
  EXPECT_DOUBLE_EQ(env.reward(moving, act, moving)[1].item<double>(), 2.0 - 0.15);
}

}  // namespace
}  // namespace cdm::envs
