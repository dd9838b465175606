#include "cdm/contraction/certificate.h"

#include <cmath>

#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "cdm/core/random.h"

using namespace cdm;
using namespace cdm::contraction;

namespace {

// x' = A x (the controller acts with u = 0 and the model ignores it): one combined member.
struct ZeroInputLinearLoop {
  torch::Tensor A;
  Dynamics f;
  Controller pi;
  explicit ZeroInputLinearLoop(torch::Tensor a) : A(std::move(a)) {
    f = [A = A](const torch::Tensor& x, const torch::Tensor& u) {
      return (torch::matmul(x, A.t().to(x.scalar_type())) + 0 * u.sum(-1, true)).unsqueeze(0);
    };
    pi = [](const torch::Tensor& x) { return torch::zeros({x.size(0), 1}, x.options()); };
  }
};

MetricFunction constant_metric(const torch::Tensor& M) {
  return [M](const torch::Tensor& x) { return M.to(x.scalar_type()).expand({x.size(0), M.size(0), M.size(1)}); };
}

// σ_max² of [[a, b], [0, a]]: a² + b²/2 + sqrt(a²b² + b⁴/4).
double upper_triangular_gain(double a, double b) { return a * a + b * b / 2 + std::sqrt(a * a * b * b + b * b * b * b / 4); }

}  // namespace

TEST(Certificate, WilsonIntervalMatchesTheClosedForm) {
  const auto p = wilson_interval(8, 10);
  EXPECT_DOUBLE_EQ(p.value, 0.8);
  EXPECT_NEAR(p.low, 0.4902, 1e-4);  // Wilson score interval, z = 1.96
  EXPECT_NEAR(p.high, 0.9433, 1e-4);
  EXPECT_EQ(wilson_interval(0, 50).low, 0.0);
  EXPECT_NEAR(wilson_interval(0, 50).high, 0.0714, 1e-4);
  EXPECT_EQ(wilson_interval(50, 50).high, 1.0);
  EXPECT_THROW(wilson_interval(3, 2), Error);
}

TEST(Certificate, WorstCaseGainIsTheGeneralisedEigenvalueInClosedForm) {
  // Under M = diag(1, d²), A = [[a, b], [0, a]] is similar to [[a, b/d], [0, a]]: the largest
  // E_{t+1}/E_t is its σ_max².
  const double a = 0.5, b = 2.0, d = 10.0;
  const auto A = torch::tensor({{a, b}, {0.0, a}}, torch::kDouble).unsqueeze(0);
  const auto M = torch::tensor({{1.0, 0.0}, {0.0, d * d}}, torch::kDouble).unsqueeze(0);
  EXPECT_NEAR(worst_case_gain(A, M, M).item<double>(), upper_triangular_gain(a, b / d), 1e-12);
  const auto I = torch::eye(2, torch::kDouble).unsqueeze(0);
  EXPECT_NEAR(worst_case_gain(A, I, I).item<double>(), upper_triangular_gain(a, b), 1e-12);
  // No sampled direction exceeds it, and the best of many comes close.
  const auto xi = torch::randn({20000, 2}, torch::kDouble);
  const auto Mq = M[0];
  const auto e0 = (torch::matmul(xi, Mq) * xi).sum(-1);
  const auto dx = torch::matmul(xi, A[0].t());
  const auto ratio = (torch::matmul(dx, Mq) * dx).sum(-1) / e0;
  EXPECT_LE(ratio.max().item<double>(), upper_triangular_gain(a, b / d) * (1 + 1e-12));
  EXPECT_GT(ratio.max().item<double>(), 0.99 * upper_triangular_gain(a, b / d));
  EXPECT_THROW(worst_case_gain(A, torch::zeros_like(M), M), Error);
}

TEST(Certificate, LinearSystemWithAKnownMetricIsCertifiedEverywhere) {
  seed_torch(1);
  // Contracting under diag(1, 100) at rate sqrt(0.372) ≈ 0.61, not under the identity (gain 4.49).
  ZeroInputLinearLoop loop(torch::tensor({{0.5, 2.0}, {0.0, 0.5}}, torch::kDouble));
  const auto M = torch::tensor({{1.0, 0.0}, {0.0, 100.0}}, torch::kDouble);
  const auto states = torch::randn({3000, 2}, torch::kDouble);
  OneStepOptions o;
  o.alpha = 0.8;
  const auto c = one_step_certificate(constant_metric(M), loop.f, loop.pi, {}, states, o);
  EXPECT_EQ(c.random_direction.value, 1.0);
  EXPECT_EQ(c.sampled_worst.value, 1.0);
  EXPECT_EQ(c.exact_worst.value, 1.0);
  EXPECT_GT(c.exact_worst.low, 0.998);
  EXPECT_NEAR(c.median_worst_gain, upper_triangular_gain(0.5, 0.2), 1e-9);
  EXPECT_NEAR(c.lambda_min, 1.0, 1e-12);
  EXPECT_NEAR(c.lambda_max, 100.0, 1e-9);
  const auto euclid = one_step_certificate({}, loop.f, loop.pi, {}, states, o);
  EXPECT_EQ(euclid.exact_worst.value, 0.0);
  EXPECT_EQ(euclid.sampled_worst.value, 0.0);  // 32 directions always include an expanding one
  EXPECT_GT(euclid.random_direction.value, 0.0);
  // An expanding system fails everywhere, in every direction.
  ZeroInputLinearLoop expanding(1.2 * torch::eye(2, torch::kDouble));
  const auto e = one_step_certificate(constant_metric(M), expanding.f, expanding.pi, {}, states, o);
  EXPECT_EQ(e.random_direction.value, 0.0);
  EXPECT_EQ(e.exact_worst.value, 0.0);
  EXPECT_NEAR(e.median_worst_gain, 1.44, 1e-9);
}

TEST(Certificate, ModelDecayFollowsTheAnalyticRate) {
  seed_torch(2);
  ZeroInputLinearLoop loop(0.7 * torch::eye(3, torch::kDouble));
  const auto decay = model_energy_decay({}, loop.f, loop.pi, {}, torch::randn({50, 3}, torch::kDouble), 10);
  ASSERT_EQ(decay.size(), 11u);
  for (size_t t = 0; t < decay.size(); ++t) EXPECT_NEAR(decay[t], std::pow(0.49, t), 1e-9 * std::pow(0.49, t)) << t;
}

TEST(Certificate, ClosedLoopJacobianIncludesThePolicy) {
  // x' = x + u with u = −K x: J = I − K.
  const auto K = torch::tensor({{0.3, 0.1}, {0.0, 0.4}}, torch::kDouble);
  const Dynamics f = [](const torch::Tensor& x, const torch::Tensor& u) { return (x + u).unsqueeze(0); };
  const Controller pi = [K](const torch::Tensor& x) { return -torch::matmul(x, K.t()); };
  const auto lin = closed_loop_jacobian(f, pi, {}, torch::randn({4, 2}, torch::kDouble));
  const auto expected = (torch::eye(2, torch::kDouble) - K).expand({4, 2, 2});
  EXPECT_TRUE(torch::allclose(lin.jacobian, expected, 1e-12, 1e-12));
}

TEST(Certificate, ExponentialFitRecoversRateAndConstant) {
  std::vector<std::vector<double>> ratios;
  for (int t = 0; t <= 20; ++t) ratios.push_back({2.0 * std::exp(-0.3 * t), 0.5 * std::exp(-0.3 * t)});
  ratios[0] = {1.0, 1.0};
  const auto fit = fit_exponential_bound(ratios);
  EXPECT_NEAR(fit.lambda, 0.3, 0.03);
  // The bound holds at every point with the smallest C.
  double worst = 0.0;
  for (size_t t = 0; t < ratios.size(); ++t)
    for (double r : ratios[t]) worst = std::max(worst, r / (fit.C * std::exp(-fit.lambda * t)));
  EXPECT_NEAR(worst, 1.0, 1e-12);
  EXPECT_EQ(fit.points, 42);
  EXPECT_THROW(fit_exponential_bound({{1.0}}), Error);
}
