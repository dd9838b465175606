#include <gtest/gtest.h>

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
