#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "cdm/models/gaussian_policy.h"
#include "tests/support/counting_allocator.h"
#include "tests/support/gradcheck.h"

using namespace cdm;
using models::GaussianPolicy;
using models::GaussianPolicyOptions;

namespace {

GaussianPolicyOptions options(int64_t n, int64_t m) {
  GaussianPolicyOptions o;
  o.obs_dim = n;
  o.act_dim = m;
  o.hidden = {32, 32};
  o.act_low.assign(static_cast<size_t>(m), -2.0);
  o.act_high.assign(static_cast<size_t>(m), 1.0);
  return o;
}

}  // namespace

TEST(GaussianPolicy, ActIntoEqualsTheTensorPathAndAllocatesNothing) {
  seed_torch(7);
  GaussianPolicy policy(options(5, 3));
  const std::vector<double> obs{0.3, -1.2, 0.7, 2.0, -0.1};
  const auto row = torch::tensor(obs, torch::kDouble).to(torch::kFloat).unsqueeze(0);
  std::vector<double> action(3);

  policy->act_into(obs.data(), action.data(), /*deterministic=*/true);
  const auto mean = policy->mean_action(row);
  for (int j = 0; j < 3; ++j) EXPECT_EQ(action[j], mean[0][j].item<double>()) << j;

  // The same draw as sample() from the same generator state.
  seed_torch(11);
  policy->act_into(obs.data(), action.data(), /*deterministic=*/false);
  seed_torch(11);
  const auto sampled = policy->sample(row).action;
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(action[j], sampled[0][j].item<double>()) << j;  // the same kernels: bit for bit
    EXPECT_GE(action[j], -2.0);
    EXPECT_LE(action[j], 1.0);
  }

  test::CountingCpuAllocator counter;
  for (int i = 0; i < 100; ++i) policy->act_into(obs.data(), action.data(), i % 2 == 0);
  EXPECT_EQ(counter.count(), 0);
  const auto probe = torch::empty({8});  // the counter sees LibTorch's CPU allocations
  EXPECT_EQ(counter.count(), 1);
}

TEST(GaussianPolicy, ActIntoInDoublePrecisionUsesTheTensorPath) {
  seed_torch(8);
  GaussianPolicy policy(options(2, 1));
  policy->to(torch::kDouble);
  const std::vector<double> obs{0.5, -0.5};
  double action = 0.0;
  policy->act_into(obs.data(), &action, true);
  EXPECT_NEAR(action, policy->mean_action(torch::tensor({{0.5, -0.5}}, torch::kDouble)).item<double>(), 1e-12);
}

TEST(GaussianPolicy, MeanActionTangentIsTheJacobianVectorProduct) {
  seed_torch(9);
  GaussianPolicy policy(options(4, 2));
  policy->to(torch::kDouble);
  const auto x = torch::randn({16, 4}, torch::kDouble), dx = torch::randn({16, 4}, torch::kDouble);
  const auto [a, da] = policy->mean_action_tangent(x, dx);
  EXPECT_TRUE(torch::allclose(a, policy->mean_action(x), 0, 1e-14));
  const auto ref = test::reference_jvp([&](const torch::Tensor& o) { return policy->mean_action(o); }, x, dx);
  EXPECT_LT((da - ref).abs().max().item<double>(), 1e-12);
}

TEST(GaussianPolicy, FusedSampleEqualsTheTensorOpsToSecondOrder) {
  seed_torch(12);
  GaussianPolicy policy(options(3, 4));
  // Some raw log-stds beyond both clamp bounds; the action box is [−2, 1].
  const auto mean0 = torch::randn({16, 4}) * 2.0;
  auto raw0 = torch::randn({16, 4});
  raw0[0][0] = -25.0;
  raw0[1][1] = 3.0;
  const auto eps = torch::randn({16, 4});
  const auto w_a = torch::randn({16, 4}), w_lp = torch::randn({16}), w_ma = torch::randn({16, 4});
  auto run = [&](bool fused, bool which_outputs_all) {
    auto mean = mean0.clone().requires_grad_(true), raw = raw0.clone().requires_grad_(true);
    const auto s = fused ? policy->sample_from(mean, raw, eps) : policy->composite_sample_from(mean, raw, eps);
    auto loss = (s.action * w_a).sum() + (s.log_prob * w_lp).sum();
    if (which_outputs_all) loss = loss + (s.mean_action * w_ma).sum();
    const auto g = torch::autograd::grad({loss}, {mean, raw}, {}, /*retain_graph=*/true, /*create_graph=*/true);
    const auto g2 = torch::autograd::grad({g[0].square().sum() + g[1].square().sum()}, {mean, raw}, {},
                                          /*retain_graph=*/false, /*create_graph=*/false, /*allow_unused=*/true);
    // First order without create_graph: the fused node's own loop.
    auto mean_b = mean0.clone().requires_grad_(true), raw_b = raw0.clone().requires_grad_(true);
    const auto sb = fused ? policy->sample_from(mean_b, raw_b, eps) : policy->composite_sample_from(mean_b, raw_b, eps);
    auto loss_b = (sb.action * w_a).sum() + (sb.log_prob * w_lp).sum();
    if (which_outputs_all) loss_b = loss_b + (sb.mean_action * w_ma).sum();
    const auto gb = torch::autograd::grad({loss_b}, {mean_b, raw_b});
    return std::vector<torch::Tensor>{s.action, s.log_prob, s.mean_action, g[0], g[1], g2[0], g2[1], gb[0], gb[1]};
  };
  for (const bool all : {true, false}) {
    const auto got = run(true, all), want = run(false, all);
    for (size_t i = 0; i < got.size(); ++i) {
      ASSERT_EQ(got[i].defined(), want[i].defined()) << i;
      if (got[i].defined()) {
        EXPECT_TRUE(torch::allclose(got[i], want[i], 1e-4, 1e-5))
            << i << ": max diff " << (got[i] - want[i]).abs().max().item<double>();
      }
    }
  }
  // The clamped entries get no gradient through their raw value.
  auto raw = raw0.clone().requires_grad_(true);
  const auto s = policy->sample_from(mean0, raw, eps);
  const auto g = torch::autograd::grad({s.log_prob.sum() + s.action.sum()}, {raw})[0];
  EXPECT_EQ(g[0][0].item<float>(), 0.0f);
  EXPECT_EQ(g[1][1].item<float>(), 0.0f);
  // Mismatched inputs are an error naming the shapes, not a read out of bounds.
  EXPECT_THROW(policy->sample_from(mean0, raw0, torch::randn({16, 3})), Error);
  EXPECT_THROW(policy->sample_from(mean0.narrow(1, 0, 3), raw0.narrow(1, 0, 3), eps.narrow(1, 0, 3)), Error);
  EXPECT_THROW(policy->sample_from(mean0, raw0.to(torch::kDouble), eps), Error);
  EXPECT_THROW(policy->sample_from(mean0, torch::Tensor(), eps), Error);
  // Double precision takes the tensor ops.
  policy->to(torch::kDouble);
  const auto sd = policy->sample(torch::randn({2, 3}, torch::kDouble));
  EXPECT_EQ(sd.log_prob.scalar_type(), torch::kDouble);
}
