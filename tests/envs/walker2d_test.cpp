// Walker2d against ENV_SPEC.md section 6 (Gymnasium Walker2d-v4 / v5).

#include "envs/walker2d.h"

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

constexpr double kDeg = M_PI / 180.0;

EnvOptions v5() {
  EnvOptions o;
  o.version = 5;
  return o;
}

// qpos then qvel: the walker upright with its torso at height z and angle `angle`,
// all joints straight, at rest but for the forward velocity vx.
std::vector<double> upright(double z, double angle = 0.0, double vx = 0.0) {
  std::vector<double> s(18, 0.0);
  s[1] = z;
  s[2] = angle;
  s[9] = vx;
  return s;
}

TEST(Walker2d, CompiledModelMatchesTheReference) {
  for (int version : {4, 5}) {
    EnvOptions o;
    o.version = version;
    Walker2d env(o);
    const mjModel* m = env.model();
    SCOPED_TRACE(fmt::format("v{}", version));
    EXPECT_EQ(m->nq, 9);
    EXPECT_EQ(m->nv, 9);
    EXPECT_EQ(m->nu, 6);
    EXPECT_EQ(m->ngeom, 8);
    EXPECT_EQ(m->opt.integrator, mjINT_RK4);
    EXPECT_EQ(m->opt.timestep, 0.002);
    EXPECT_EQ(m->opt.gravity[2], -9.81);

    struct Body {
      const char* name;
      int parent;
      double pos[3];
      double mass;
    };
    const Body bodies[] = {{"world", 0, {0, 0, 0}, 0.0},           {"torso", 0, {0, 0, 1.25}, 3.665191},
                           {"thigh", 1, {0, 0, -0.2}, 4.057891},     {"leg", 2, {0, 0, -0.7}, 2.781357},
                           {"foot", 3, {0.2, 0, -0.35}, 3.166725},   {"thigh_left", 1, {0, 0, -0.2}, 4.057891},
                           {"leg_left", 5, {0, 0, -0.7}, 2.781357}, {"foot_left", 6, {0.2, 0, -0.35}, 3.166725}};
    ASSERT_EQ(m->nbody, 8);
    double total = 0;
    for (int b = 0; b < 8; ++b) {
      EXPECT_STREQ(mj_id2name(m, mjOBJ_BODY, b), bodies[b].name);
      EXPECT_EQ(m->body_parentid[b], bodies[b].parent) << b;
      for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(m->body_pos[3 * b + k], bodies[b].pos[k]) << b;
      EXPECT_NEAR(m->body_mass[b], bodies[b].mass, 5e-7) << bodies[b].name;
      total += m->body_mass[b];
    }
    EXPECT_NEAR(total, 23.677137, 5e-7);

    struct Joint {
      const char* name;
      int type;
      double axis[3];
      double pos[3];
      double lo, hi, damping, armature;
    };
    const Joint joints[] = {
        {"rootx", mjJNT_SLIDE, {1, 0, 0}, {0, 0, -1.25}, 0, 0, 0, 0},
        {"rootz", mjJNT_SLIDE, {0, 0, 1}, {0, 0, -1.25}, 0, 0, 0, 0},
        {"rooty", mjJNT_HINGE, {0, 1, 0}, {0, 0, 0}, 0, 0, 0, 0},
        {"thigh_joint", mjJNT_HINGE, {0, -1, 0}, {0, 0, 0}, -150 * kDeg, 0, 0.1, 0.01},
        {"leg_joint", mjJNT_HINGE, {0, -1, 0}, {0, 0, 0.25}, -150 * kDeg, 0, 0.1, 0.01},
        {"foot_joint", mjJNT_HINGE, {0, -1, 0}, {-0.2, 0, 0.1}, -45 * kDeg, 45 * kDeg, 0.1, 0.01},
        {"thigh_left_joint", mjJNT_HINGE, {0, -1, 0}, {0, 0, 0}, -150 * kDeg, 0, 0.1, 0.01},
        {"leg_left_joint", mjJNT_HINGE, {0, -1, 0}, {0, 0, 0.25}, -150 * kDeg, 0, 0.1, 0.01},
        {"foot_left_joint", mjJNT_HINGE, {0, -1, 0}, {-0.2, 0, 0.1}, -45 * kDeg, 45 * kDeg, 0.1, 0.01}};
    ASSERT_EQ(m->njnt, 9);
    for (int j = 0; j < 9; ++j) {
      const auto& e = joints[j];
      EXPECT_STREQ(mj_id2name(m, mjOBJ_JOINT, j), e.name);
      EXPECT_EQ(m->jnt_type[j], e.type) << e.name;
      for (int k = 0; k < 3; ++k) EXPECT_EQ(m->jnt_axis[3 * j + k], e.axis[k]) << e.name;
      for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(m->jnt_pos[3 * j + k], e.pos[k]) << e.name;
      EXPECT_EQ(m->jnt_limited[j] != 0, j >= 3) << e.name;
      if (j >= 3) {
        EXPECT_NEAR(m->jnt_range[2 * j], e.lo, 1e-12) << e.name;
        EXPECT_NEAR(m->jnt_range[2 * j + 1], e.hi, 1e-12) << e.name;
      }
      EXPECT_EQ(m->jnt_stiffness[j], 0.0) << e.name;
      EXPECT_EQ(m->dof_damping[j], e.damping) << e.name;
      EXPECT_EQ(m->dof_armature[j], e.armature) << e.name;
    }
    EXPECT_EQ(m->qpos0[1], 1.25);  // rootz ref: qpos[1] is the torso height
    for (int j = 0; j < 9; ++j) {
      if (j != 1) {
        EXPECT_EQ(m->qpos0[j], 0.0);
      }
    }
    for (int a = 0; a < 6; ++a) {
      EXPECT_EQ(m->actuator_trnid[2 * a], 3 + a);
      EXPECT_EQ(m->actuator_gear[6 * a], 100.0);
      EXPECT_TRUE(m->actuator_ctrllimited[a]);
      EXPECT_EQ(m->actuator_ctrlrange[2 * a], -1.0);
      EXPECT_EQ(m->actuator_ctrlrange[2 * a + 1], 1.0);
    }
    // Geoms: radius, half-length, friction.
    struct Geom {
      const char* name;
      double radius, half_length, friction;
    };
    const Geom geoms[] = {{"torso_geom", 0.05, 0.2, 0.9},      {"thigh_geom", 0.05, 0.225, 0.9},
                          {"leg_geom", 0.04, 0.25, 0.9},        {"foot_geom", 0.06, 0.1, version == 4 ? 0.9 : 1.9},
                          {"thigh_left_geom", 0.05, 0.225, 0.9}, {"leg_left_geom", 0.04, 0.25, 0.9},
                          {"foot_left_geom", 0.06, 0.1, 1.9}};
    EXPECT_EQ(m->geom_type[0], mjGEOM_PLANE);
    EXPECT_EQ(m->geom_friction[0], 0.7);
    EXPECT_EQ(m->geom_conaffinity[0], 1);
    for (int g = 1; g < 8; ++g) {
      const auto& e = geoms[g - 1];
      EXPECT_STREQ(mj_id2name(m, mjOBJ_GEOM, g), e.name);
      EXPECT_EQ(m->geom_type[g], mjGEOM_CAPSULE);
      EXPECT_EQ(m->geom_size[3 * g], e.radius) << e.name;
      EXPECT_EQ(m->geom_size[3 * g + 1], e.half_length) << e.name;
      EXPECT_EQ(m->geom_friction[3 * g], e.friction) << e.name;
      EXPECT_EQ(m->geom_friction[3 * g + 1], 0.1);
      EXPECT_EQ(m->geom_contype[g], 1);
      EXPECT_EQ(m->geom_conaffinity[g], 0);
      EXPECT_EQ(m->geom_condim[g], 3);
      EXPECT_DOUBLE_EQ(m->geom_solref[2 * g], 0.02);
      EXPECT_DOUBLE_EQ(m->geom_solimp[5 * g], 0.9);
    }
  }
}

TEST(Walker2d, JointFramesAtQpos0) {
  Walker2d env;
  env.set_state(upright(1.25));
  const mjData* d = env.data();
  // World positions of the joint anchors: hips 1.05, knees 0.6, ankles 0.1.
  const double z[] = {0.0, 0.0, 1.25, 1.05, 0.6, 0.1, 1.05, 0.6, 0.1};
  for (int j = 2; j < 9; ++j) EXPECT_NEAR(d->xanchor[3 * j + 2], z[j], 1e-12) << j;
  const int foot = mj_name2id(env.model(), mjOBJ_BODY, "foot");
  EXPECT_NEAR(d->xpos[3 * foot], 0.2, 1e-12);
  EXPECT_NEAR(d->xpos[3 * foot + 2], 0.0, 1e-12);
}

TEST(Walker2d, ModelsOfTheTwoVersionsDifferOnlyInTheRightFootFriction) {
  Walker2d a, b(v5());
  const mjModel *m4 = a.model(), *m5 = b.model();
  const int foot = mj_name2id(m4, mjOBJ_GEOM, "foot_geom");
  for (int i = 0; i < 3 * m4->ngeom; ++i) {
    if (i == 3 * foot) continue;
    EXPECT_EQ(m4->geom_friction[i], m5->geom_friction[i]) << i;
  }
  EXPECT_EQ(m4->geom_friction[3 * foot], 0.9);
  EXPECT_EQ(m5->geom_friction[3 * foot], 1.9);
  for (int i = 0; i < m4->nbody; ++i) EXPECT_EQ(m4->body_mass[i], m5->body_mass[i]);
  for (int i = 0; i < 3 * m4->nbody; ++i) EXPECT_EQ(m4->body_inertia[i], m5->body_inertia[i]);
  for (int i = 0; i < 3 * m4->njnt; ++i) EXPECT_EQ(m4->jnt_pos[i], m5->jnt_pos[i]);
  for (int i = 0; i < 3 * m4->ngeom; ++i) EXPECT_EQ(m4->geom_size[i], m5->geom_size[i]);
  // Once the right foot touches the floor the dynamics differ.
  a.reset(3);
  b.reset(3);
  const int floor = 0;
  bool foot_contact = false;
  for (int t = 0; t < 40; ++t) {
    a.step(std::vector<double>(6, 0.0));
    b.step(std::vector<double>(6, 0.0));
    for (int c = 0; c < a.data()->ncon; ++c) {
      const auto& con = a.data()->contact[c];
      foot_contact = foot_contact || (con.geom1 == floor && con.geom2 == foot) || (con.geom2 == floor && con.geom1 == foot);
    }
  }
  EXPECT_TRUE(foot_contact);
  EXPECT_NE(a.state(), b.state());
}

TEST(Walker2d, SpecAndObservationLayoutWithTheVelocityClip) {
  Walker2d env;
  EXPECT_EQ(env.spec().obs_dim, 17);
  EXPECT_EQ(env.spec().act_dim, 6);
  EXPECT_EQ(env.spec().state_dim, 18);
  EXPECT_EQ(env.spec().dt, 0.002 * 4);
  EXPECT_EQ(env.frame_skip(), 4);
  EXPECT_EQ(make_env("walker2d")->spec().max_episode_steps, 1000);
  std::vector<double> s(18);
  for (int i = 0; i < 9; ++i) s[i] = 0.01 * i;
  s[1] = 1.6;
  const double v[9] = {15.0, -12.0, 3.0, 10.0, -10.0, 9.99, -10.01, 0.5, 40.0};
  for (int i = 0; i < 9; ++i) s[9 + i] = v[i];
  env.set_state(s);
  double obs[17];
  env.observe(obs);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(obs[i], s[1 + i]) << i;
  const double clipped[9] = {10.0, -10.0, 3.0, 10.0, -10.0, 9.99, -10.0, 0.5, 10.0};
  for (int i = 0; i < 9; ++i) EXPECT_EQ(obs[8 + i], clipped[i]) << i;
  EXPECT_EQ(env.state()[9], 15.0);  // the dynamics keep the full velocity
}

TEST(Walker2d, HealthyTestIsStrict) {
  EXPECT_FALSE(Walker2d::is_healthy(0.8, 0.0));
  EXPECT_TRUE(Walker2d::is_healthy(std::nextafter(0.8, 1.0), 0.0));
  EXPECT_FALSE(Walker2d::is_healthy(2.0, 0.0));
  EXPECT_TRUE(Walker2d::is_healthy(std::nextafter(2.0, 0.0), 0.0));
  EXPECT_FALSE(Walker2d::is_healthy(1.25, 1.0));
  EXPECT_FALSE(Walker2d::is_healthy(1.25, -1.0));
  EXPECT_TRUE(Walker2d::is_healthy(1.25, std::nextafter(1.0, 0.0)));
  EXPECT_TRUE(Walker2d::is_healthy(1.25, std::nextafter(-1.0, 0.0)));

  Walker2d env;
  const auto obs = torch::tensor({{0.8, 0.0}, {0.8000001, 0.0}, {2.0, 0.0}, {1.9999999, 0.0}, {1.25, 1.0},
                                  {1.25, -0.9999999}, {1.25, -1.0}},
                                 torch::kDouble);
  auto full = torch::zeros({7, 17}, torch::kDouble);
  full.narrow(1, 0, 2).copy_(obs);
  const auto term = env.terminated(full);
  const bool expected[] = {true, false, true, false, true, false, true};
  for (int i = 0; i < 7; ++i) EXPECT_EQ(term[i].item<bool>(), expected[i]) << i;
  EXPECT_TRUE(torch::equal(env.terminated(full.to(torch::kFloat)), term));
}

// Free flight: 8 ms of fall move the torso by g·t²/2 ≈ 0.3 mm.
TEST(Walker2d, TerminationIsJudgedOnThePostStepState) {
  for (int version : {4, 5}) {
    EnvOptions o;
    o.version = version;
    Walker2d env(o);
    SCOPED_TRACE(fmt::format("v{}", version));
    const std::vector<double> zero(6, 0.0);
    env.set_state(upright(2.001));  // above the healthy range before and after
    auto r = env.step(zero);
    EXPECT_TRUE(r.terminated);
    EXPECT_GT(r.obs[0], 2.0);
    EXPECT_EQ(env.last_info().reward_survive, version == 4 ? 1.0 : 0.0);
    env.set_state(upright(2.0001));  // unhealthy before, healthy after the fall
    r = env.step(zero);
    EXPECT_LT(r.obs[0], 2.0);
    EXPECT_FALSE(r.terminated);
    EXPECT_EQ(env.last_info().reward_survive, 1.0);
    env.set_state(upright(1.5, 1.001));
    r = env.step(zero);
    EXPECT_TRUE(r.terminated);
    EXPECT_EQ(r.reward, (env.last_info().reward_forward + (version == 4 ? 1.0 : 0.0)) - 0.0);
    env.set_state(upright(1.5, -0.999));
    EXPECT_FALSE(env.step(zero).terminated);
    env.set_state(upright(1.5, -1.001));
    EXPECT_TRUE(env.step(zero).terminated);
  }
}

TEST(Walker2d, RewardDecomposesIntoForwardHealthyAndControl) {
  Walker2d env;
  env.set_state(upright(1.9, 0.0, 2.0));  // free flight at 2 m/s
  auto r = env.step(std::vector<double>(6, 0.0));
  EXPECT_EQ(env.data()->ncon, 0);
  EXPECT_NEAR(env.last_info().reward_forward, 2.0, 1e-9);
  EXPECT_EQ(env.last_info().x_velocity, env.state()[0] / 0.008);
  EXPECT_EQ(env.last_info().reward_survive, 1.0);
  EXPECT_EQ(env.last_info().reward_ctrl, 0.0);
  EXPECT_EQ(r.reward, env.last_info().reward_forward + 1.0);

  const std::vector<double> a = {1.0, -0.5, 0.25, 0.0, 2.0, -1.0};  // raw, 2.0 is clamped by MuJoCo
  const double x0 = env.state()[0];
  r = env.step(a);
  EXPECT_DOUBLE_EQ(env.last_info().reward_ctrl, -1e-3 * (1.0 + 0.25 + 0.0625 + 0.0 + 4.0 + 1.0));
  EXPECT_EQ(env.last_info().x_velocity, (env.state()[0] - x0) / env.spec().dt);
  EXPECT_EQ(r.reward, (env.last_info().reward_forward + 1.0) + env.last_info().reward_ctrl);
}

TEST(Walker2d, ResetDistributionStaysInItsBounds) {
  Walker2d env;
  env.seed(14);
  double obs[17];
  for (int i = 0; i < 3000; ++i) {
    env.reset_into(obs);
    const auto s = env.state();
    ASSERT_LE(std::abs(s[0]), 0.005);
    ASSERT_LE(std::abs(s[1] - 1.25), 0.005);
    for (int k = 2; k < 18; ++k) ASSERT_LE(std::abs(s[k]), 0.005) << k;
    ASSERT_TRUE(Walker2d::is_healthy(obs[0], obs[1]));
  }
  EnvOptions nominal;
  nominal.reset_noise = 0;
  Walker2d quiet(nominal);
  quiet.reset(2);
  EXPECT_EQ(quiet.state(), upright(1.25));
}

TEST(Walker2d, V5WithholdsTheHealthyRewardOnTheTerminatingStep) {
  Walker2d w4, w5(v5());
  // Tilted beyond 1 rad in free flight: the feet's friction does not matter, so both
  // versions move identically and only the healthy reward differs.
  const auto s = upright(1.5, 1.2, 0.7);
  w4.set_state(s);
  w5.set_state(s);
  const std::vector<double> a = {0.3, 0.0, -0.2, 0.1, 0.0, 0.0};
  const auto r4 = w4.step(a), r5 = w5.step(a);
  EXPECT_EQ(w4.state(), w5.state());
  ASSERT_TRUE(r4.terminated);
  ASSERT_TRUE(r5.terminated);
  EXPECT_EQ(w4.last_info().reward_survive, 1.0);
  EXPECT_EQ(w5.last_info().reward_survive, 0.0);
  EXPECT_EQ(w4.last_info().reward_forward, w5.last_info().reward_forward);
  EXPECT_EQ(r4.reward, (w4.last_info().reward_forward + 1.0) + w4.last_info().reward_ctrl);
  EXPECT_EQ(r5.reward, w5.last_info().reward_forward + w5.last_info().reward_ctrl);
}

// The observation has no rootx position; the batched forward term averages the
// observed velocities (documented in walker2d.h). Its error against step() is
// measured here on random-action episodes; termination, healthy and control terms
// are exact.
TEST(Walker2d, BatchedRewardApproximatesStepWithAMeasuredError) {
  for (int version : {4, 5}) {
    EnvOptions o;
    o.version = version;
    Walker2d env(o);
    const auto t = test::collect_transitions(env, 5000, 31, 1000);
    ASSERT_GT(t.episodes, 20);  // many terminations
    EXPECT_TRUE(torch::equal(env.terminated(t.next_obs), t.terminated));
    const auto est = env.reward(t.obs, t.act, t.next_obs);
    const auto err = (est - t.reward).abs();
    const double mean_err = err.mean().item<double>(), max_err = err.max().item<double>();
    const double p99 = err.quantile(0.99).item<double>();
    const double spread = t.reward.std().item<double>();
    std::cout << fmt::format(
        "[ measured ] walker2d v{} batched forward estimate: mean |err| {:.4g}, p99 {:.4g}, max {:.4g} "
        "(reward std {:.4g})\n",
        version, mean_err, p99, max_err, spread);
    EXPECT_LT(mean_err, 0.03 * spread);
    EXPECT_LT(p99, 0.2 * spread);
  }
  // Exact when the velocity is constant; healthy term by version.
  Walker2d env4, env5(v5());
  auto obs = torch::zeros({2, 17}, torch::kDouble);
  obs.select(1, 0).fill_(1.25);
  obs.select(1, 8).fill_(1.5);
  auto next = obs.clone();
  next[1][0] = 0.5;  // fallen
  const auto act = torch::tensor({{1.0, 0.0, 0.0, 0.0, 0.0, 0.0}, {0.0, 0.0, 0.0, 0.0, 0.0, 0.0}}, torch::kDouble);
  const auto r4 = env4.reward(obs, act, next), r5 = env5.reward(obs, act, next);
  EXPECT_DOUBLE_EQ(r4[0].item<double>(), 1.5 + 1.0 - 1e-3);
  EXPECT_DOUBLE_EQ(r4[1].item<double>(), 1.5 + 1.0);
  EXPECT_DOUBLE_EQ(r5[0].item<double>(), 1.5 + 1.0 - 1e-3);
  EXPECT_DOUBLE_EQ(r5[1].item<double>(), 1.5);
}

}  // namespace
}  // namespace cdm::envs
