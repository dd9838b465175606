// CPO: the conjugate-gradient solver against a direct solve, the analytic step against the
// geometric solution of the quadratic problem with a linear constraint, and its config errors.

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "baselines/cpo/cpo.h"
#include "baselines/cpo/cpo_step.h"
#include "experiments/algorithms.h"
#include "tests/support/error_of.h"
#include "tests/support/tiny_config.h"

using namespace cdm;
using namespace cdm::baselines;
using ::testing::HasSubstr;

namespace {

torch::Tensor vec(std::initializer_list<double> v) { return torch::tensor(std::vector<double>(v), torch::kDouble); }

// max gᵀy s.t. |y|² ≤ 2δ, c + bᵀy ≤ 0 in two dimensions, by geometry: the trust region's best point
// when feasible, else the better end of the constraint line's chord, else (no feasible point) the
// point of least bᵀy.
torch::Tensor geometric_solution(const torch::Tensor& g, const torch::Tensor& b, double c, double delta) {
  const double R = std::sqrt(2 * delta);
  const auto y_u = g * (R / g.norm().item<double>());
  if (c + b.dot(y_u).item<double>() <= 0) return y_u;
  const double nb = b.norm().item<double>();
  if (c > R * nb) return -b * (R / nb);
  const auto y0 = -b * (c / (nb * nb));
  const auto u = vec({-b[1].item<double>(), b[0].item<double>()}) / nb;
  const double half = std::sqrt(R * R - c * c / (nb * nb));
  return g.dot(u).item<double>() >= 0 ? y0 + u * half : y0 - u * half;
}

// The step x = α·H⁻¹g − β·H⁻¹b of cpo_direction for explicit H.
std::pair<torch::Tensor, CpoCase> cpo_step(const torch::Tensor& H, const torch::Tensor& g, const torch::Tensor& b,
                                           double c, double delta) {
  const auto hg = torch::linalg_solve(H, g), hb = torch::linalg_solve(H, b);
  const auto d = cpo_direction(g.dot(hg).item<double>(), g.dot(hb).item<double>(), b.dot(hb).item<double>(), c, delta);
  return {hg * d.alpha - hb * d.beta, d.kind};
}

}  // namespace

TEST(CpoStep, ConjugateGradientMatchesADirectSolve) {
  torch::manual_seed(4);
  const auto M = torch::randn({10, 10}, torch::kDouble);
  const auto A = M.t().mm(M) + torch::eye(10, torch::kDouble);
  const auto b = torch::randn({10}, torch::kDouble);
  const auto x = conjugate_gradient([&](const torch::Tensor& v) { return A.mv(v); }, b, 10, 1e-30);
  EXPECT_LT((x - torch::linalg_solve(A, b)).abs().max().item<double>(), 1e-8);
  // Fewer iterations: an approximation whose residual still shrinks.
  const auto x3 = conjugate_gradient([&](const torch::Tensor& v) { return A.mv(v); }, b, 3);
  EXPECT_LT((A.mv(x3) - b).norm().item<double>(), b.norm().item<double>());
}

TEST(CpoStep, MatchesTheGeometricSolutionWithTheIdentityMetric) {
  const auto I = torch::eye(2, torch::kDouble);
  const double delta = 0.02;
  struct Case {
    torch::Tensor g, b;
    double c;
    CpoCase kind;
  };
  const std::vector<Case> cases = {
      {vec({1, 0}), vec({0, 1}), -0.5, CpoCase::unconstrained},  // the constraint is far away
      {vec({1, 0}), vec({1, 1}), 0.05, CpoCase::constrained},    // it cuts the trust region
      {vec({1, 0.3}), vec({1, 0}), -0.1, CpoCase::constrained},  // feasible now, the step would violate it
      {vec({1, 0}), vec({1, 1}), 0.5, CpoCase::recovery},        // no feasible point within the region
  };
  for (const auto& k : cases) {
    const auto [x, kind] = cpo_step(I, k.g, k.b, k.c, delta);
    EXPECT_EQ(kind, k.kind) << k.g << k.b << k.c;
    EXPECT_LT((x - geometric_solution(k.g, k.b, k.c, delta)).abs().max().item<double>(), 1e-9) << x;
  }
}

TEST(CpoStep, MatchesTheGeometricSolutionUnderAGeneralMetric) {
  // With H = LLᵀ and y = Lᵀx the problem becomes the identity one for g' = L⁻¹g, b' = L⁻¹b.
  const auto H = torch::tensor({{2.0, 0.5}, {0.5, 1.0}}, torch::kDouble);
  const auto L = torch::linalg_cholesky(H);
  const auto g = vec({0.3, 1.0}), b = vec({0.5, 1.5});
  for (double c : {-0.5, -0.05, 0.05, 0.2}) {
    const double delta = 0.01;
    const auto [x, kind] = cpo_step(H, g, b, c, delta);
    const auto gp = torch::linalg_solve_triangular(L, g.unsqueeze(1), /*upper=*/false).squeeze(1);
    const auto bp = torch::linalg_solve_triangular(L, b.unsqueeze(1), /*upper=*/false).squeeze(1);
    const auto y = geometric_solution(gp, bp, c, delta);
    const auto expected = torch::linalg_solve_triangular(L.t(), y.unsqueeze(1), /*upper=*/true).squeeze(1);
    EXPECT_LT((x - expected).abs().max().item<double>(), 1e-9) << "c " << c << " kind " << static_cast<int>(kind);
    // Feasible steps stay in the trust region and satisfy the linear constraint.
    if (kind != CpoCase::recovery) {
      EXPECT_LE(0.5 * x.dot(H.mv(x)).item<double>(), delta + 1e-12);
      EXPECT_LE(c + b.dot(x).item<double>(), 1e-12);
    }
  }
}

TEST(CpoStep, RejectsANonPositiveTrustRegion) {
  EXPECT_THROW(cpo_direction(1, 0, 1, 0, 0.0), std::exception);
}

TEST(Cpo, NeedsTheEnvironmentsCost) {
  auto c = test::tiny_config("pendulum", "cpo");
  c.env.cost = false;
  const auto msg = test::error_of([&] { experiments::make_algorithm("cpo", c, torch::kCPU); });
  EXPECT_THAT(msg, HasSubstr("env.cost"));
}
