#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "cdm/core/random.h"
#include "cdm/models/contraction_metric.h"
#include "tests/support/gradcheck.h"

using namespace cdm;
using models::ContractionMetric;
using models::ContractionMetricConfig;

namespace {

// Smallest eigenvalue and symmetry error of a batch of matrices.
std::pair<double, double> min_eig_and_asym(const torch::Tensor& M) {
  const auto Md = M.to(torch::kDouble);
  const double asym = (Md - Md.transpose(-1, -2)).abs().max().item<double>();
  const double lmin = torch::linalg_eigvalsh(Md).select(-1, 0).min().item<double>();
  return {lmin, asym};
}

}  // namespace

TEST(ContractionMetric, SymmetricPositiveDefiniteForRandomAndExtremeStates) {
  seed_torch(0);
  for (const int64_t n : {1, 3, 17}) {
    ContractionMetricConfig c;
    ContractionMetric metric(n, c);
    for (const double scale : {1.0, 10.0, 1e3}) {
      const auto x = torch::randn({256, n}) * scale;
      const auto M = metric->forward(x);
      ASSERT_EQ(M.sizes(), (std::vector<int64_t>{256, n, n}));
      const auto [lmin, asym] = min_eig_and_asym(M);
      EXPECT_EQ(asym, 0.0) << "n=" << n << " scale=" << scale;
      // λ_min ≥ ε up to float32 rounding of the eigen decomposition input.
      EXPECT_GE(lmin, c.epsilon * (1 - 1e-3)) << "n=" << n << " scale=" << scale;
      EXPECT_TRUE(torch::isfinite(M).all().item<bool>());
    }
  }
}

TEST(ContractionMetric, EpsilonIsTheFloorOfTheSpectrumInDoublePrecision) {
  seed_torch(1);
  ContractionMetricConfig c;
  ContractionMetric metric(4, c);
  metric->to(torch::kDouble);
  const auto x = torch::randn({512, 4}, torch::kDouble) * 1e3;
  const auto s = metric->spectrum(x);
  EXPECT_GE(s.lambda_min.min().item<double>(), c.epsilon);
  EXPECT_TRUE((s.condition >= 1.0).all().item<bool>());
  EXPECT_TRUE(torch::allclose(s.condition, s.lambda_max / s.lambda_min));
}

TEST(ContractionMetric, FactorHasTheSoftplusCholeskyForm) {
  seed_torch(2);
  ContractionMetricConfig c;
  c.max_eigenvalue = 0;  // the unscaled factor
  ContractionMetric metric(5, c);
  const auto x = torch::randn({64, 5}) * 100;
  const auto L = metric->factor(x);
  EXPECT_EQ(L.triu(1).abs().max().item<double>(), 0.0);
  EXPECT_GE(L.diagonal(0, -2, -1).min().item<double>(), c.diag_offset * (1 - 1e-6));
  EXPECT_LE(L.tril(-1).abs().max().item<double>(), c.offdiag_scale * (1 + 1e-6));
  const auto M = metric->forward(x);
  EXPECT_TRUE(torch::allclose(M, torch::matmul(L, L.transpose(-1, -2)) + c.epsilon * torch::eye(5), 1e-5, 1e-6));
}

TEST(ContractionMetric, DefaultMetricIsBoundedAboveAndBelow) {
  seed_torch(5);
  const ContractionMetricConfig c;
  ASSERT_GT(c.max_eigenvalue, c.epsilon);
  ContractionMetric metric(4, c);
  {
    torch::NoGradGuard g;
    for (auto& p : metric->parameters()) p.add_(2.0);  // an unbounded metric would reach λ ≫ 10
  }
  const auto x = torch::randn({512, 4}) * 10;
  const auto s = metric->spectrum(x);
  // The bound binds: ‖L‖²_F = trace(M) − nε reaches m̄ − ε (λ_max ≥ ‖L‖²_F/n).
  const auto trace = metric->forward(x).diagonal(0, -2, -1).sum(-1).to(torch::kDouble);
  EXPECT_NEAR(trace.max().item<double>(), c.max_eigenvalue + 3 * c.epsilon, 1e-4 * c.max_eigenvalue);
  EXPECT_LE(s.lambda_max.max().item<double>(), c.max_eigenvalue * (1 + 1e-5));
  EXPECT_GE(s.lambda_min.min().item<double>(), c.epsilon * (1 - 1e-5));
}

TEST(ContractionMetric, UpperBoundHolds) {
  seed_torch(3);
  ContractionMetricConfig c;
  c.max_eigenvalue = 0.5;
  ContractionMetric metric(6, c);
  // Push the diagonal up so the bound binds.
  {
    torch::NoGradGuard g;
    for (auto& p : metric->parameters()) p.add_(0.5);
  }
  const auto x = torch::randn({256, 6}) * 10;
  const auto s = metric->spectrum(x);
  EXPECT_LE(s.lambda_max.max().item<double>(), 0.5 * (1 + 1e-5));
  EXPECT_GE(s.lambda_min.min().item<double>(), c.epsilon * (1 - 1e-3));
  c.max_eigenvalue = 1e-4;
  EXPECT_THROW(ContractionMetric(2, c), ConfigError);
}

TEST(ContractionMetric, GradientsMatchFiniteDifferences) {
  seed_torch(4);
  ContractionMetricConfig c;
  c.hidden = 8;
  c.max_eigenvalue = 3.0;
  ContractionMetric metric(3, c);
  metric->to(torch::kDouble);
  const auto x = torch::randn({4, 3}, torch::kDouble).requires_grad_(true);
  const auto w = torch::randn({4, 3, 3}, torch::kDouble);
  auto f = [&] { return (metric->forward(x) * w).sum(); };
  std::vector<torch::Tensor> inputs = metric->parameters();
  inputs.push_back(x);
  EXPECT_LT(test::max_gradient_error(f, inputs), 1e-6);
}

TEST(ContractionMetric, EnergyIsTheQuadraticFormWithoutFormingM) {
  seed_torch(6);
  for (const double bound : {0.0, 0.5}) {
    ContractionMetricConfig c;
    c.max_eigenvalue = bound;
    ContractionMetric metric(5, c);
    metric->to(torch::kDouble);
    const auto x = torch::randn({3, 7, 5}, torch::kDouble) * 3, xi = torch::randn({3, 7, 5}, torch::kDouble);
    const auto e = metric->energy(x, xi);
    EXPECT_EQ(e.sizes(), (std::vector<int64_t>{3, 7}));
    EXPECT_TRUE(torch::allclose(e, models::quadratic_form(metric->forward(x), xi), 1e-12, 1e-14)) << bound;
    // The same gradients as the quadratic form.
    auto grads = [&](const torch::Tensor& value) {
      return torch::autograd::grad({value}, metric->parameters());
    };
    const auto g1 = grads(metric->energy(x, xi).sum());
    const auto g2 = grads(models::quadratic_form(metric->forward(x), xi).sum());
    for (size_t i = 0; i < g1.size(); ++i) EXPECT_TRUE(torch::allclose(g1[i], g2[i], 1e-10, 1e-12)) << i;
  }
  ContractionMetricConfig id;
  id.fixed_identity = true;
  ContractionMetric identity(3, id);
  const auto xi = torch::randn({4, 3});
  EXPECT_TRUE(torch::allclose(identity->energy(torch::randn({4, 3}), xi), xi.square().sum(-1)));
  EXPECT_THROW(identity->energy(torch::randn({4, 3}), torch::randn({4, 2})), cdm::Error);
  EXPECT_THROW(identity->energy(torch::randn({4, 2}), torch::randn({4, 2})), cdm::Error);
}

TEST(ContractionMetric, FixedIdentityAblation) {
  ContractionMetricConfig c;
  c.fixed_identity = true;
  ContractionMetric metric(3, c);
  const auto M = metric->forward(torch::randn({7, 3}));
  EXPECT_TRUE(torch::equal(M, torch::eye(3).expand({7, 3, 3})));
}

TEST(ContractionMetric, SameSeedSameOutputs) {
  auto run = [] {
    seed_torch(11);
    ContractionMetric metric(4, ContractionMetricConfig{});
    return metric->forward(torch::randn({32, 4}));
  };
  EXPECT_TRUE(torch::equal(run(), run()));
}
