// PlanarCom against MuJoCo's own centre-of-mass kinematics (subtree_com and
// subtree_linvel of the root body).

#include "envs/planar_com.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "envs/mujoco_env.h"

namespace cdm::envs {
namespace {

void check_against_mujoco(const std::string& model_name) {
  SCOPED_TRACE(model_name);
  const auto model = embedded_model(model_name);
  const mjModel* m = model.get();
  const PlanarCom com(m);
  EXPECT_EQ(com.hinges(), 7);
  const auto d = make_mj_data(m);
  Rng rng(7);
  const int n = 200;
  auto angles = torch::empty({n, com.hinges()}, torch::kDouble);
  auto rates = torch::empty({n, com.hinges()}, torch::kDouble);
  std::vector<double> want_offset(n), want_rate(n);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < m->nq; ++k) d->qpos[k] = m->qpos0[k] + rng.uniform(-2.0, 2.0);
    for (int k = 0; k < m->nv; ++k) d->qvel[k] = rng.uniform(-5.0, 5.0);
    mj_forward(m, d.get());
    mj_subtreeVel(m, d.get());
    for (int h = 0; h < com.hinges(); ++h) {
      angles[i][h] = d->qpos[com.hinge_qpos()[h]];
      rates[i][h] = d->qvel[com.hinge_dof()[h]];
    }
    // Root body 1; its slid origin is at body_pos + rootx.
    want_offset[i] = d->subtree_com[3] - (m->body_pos[3] + d->qpos[0]);
    want_rate[i] = d->subtree_linvel[3] - d->qvel[0];
  }
  const auto [offset, rate] = com.offset(angles, rates);
  for (int i = 0; i < n; ++i) {
    ASSERT_NEAR(offset[i].item<double>(), want_offset[i], 1e-12) << i;
    ASSERT_NEAR(rate[i].item<double>(), want_rate[i], 1e-11) << i;
  }
  const auto [offset32, rate32] = com.offset(angles.to(torch::kFloat), rates.to(torch::kFloat));
  EXPECT_EQ(offset32.scalar_type(), torch::kFloat);
  EXPECT_LT((offset32.to(torch::kDouble) - offset).abs().max().item<double>(), 1e-5);
  EXPECT_LT((rate32.to(torch::kDouble) - rate).abs().max().item<double>(), 1e-4);
}

TEST(PlanarCom, MatchesMuJoCosCentreOfMassForHalfCheetah) { check_against_mujoco("half_cheetah"); }

TEST(PlanarCom, MatchesMuJoCosCentreOfMassForWalker2d) { check_against_mujoco("walker2d"); }

TEST(PlanarCom, RejectsNonPlanarModels) {
  try {
    PlanarCom com(embedded_model("reacher").get());
    FAIL() << "no exception";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("not planar"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace cdm::envs
