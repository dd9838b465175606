// CPO: the conjugate-gradient solver against a direct solve, the analytic step against the
// geometric solution of the quadratic problem with a linear constraint, the episode-cost estimate
// (also over lockstep rollouts in which no episode ends), the line search's acceptance test, and
// its config errors.

#include <cmath>
#include <sstream>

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

TEST(CpoCost, TheFinishedEpisodesGiveTheEstimate) {
  const auto e = estimate_episode_cost(3, 40.0, 1000.0, {}, 0.01, 1000, 128);
  EXPECT_EQ(e.cost, 40.0);
  EXPECT_EQ(e.length, 1000.0);
  // They replace an older estimate.
  const auto f = estimate_episode_cost(1, 12.0, 180.0, {40.0, 1000.0}, 0.5, 1000, 128);
  EXPECT_EQ(f.cost, 12.0);
  EXPECT_EQ(f.length, 180.0);
}

TEST(CpoCost, WithoutAFinishedEpisodeTheLastEstimateStands) {
  const double nan = std::nan("");
  const auto e = estimate_episode_cost(0, nan, nan, {40.0, 1000.0}, 0.9, 1000, 128);
  EXPECT_EQ(e.cost, 40.0);
  EXPECT_EQ(e.length, 1000.0);
  // Finished episodes of unknown length (an older checkpoint's) do not count.
  const auto f = estimate_episode_cost(2, 30.0, nan, {40.0, 1000.0}, 0.9, 1000, 128);
  EXPECT_EQ(f.cost, 40.0);
}

TEST(CpoCost, BeforeAnyEpisodeFinishedAWholeEpisodeIsExtrapolated) {
  const double nan = std::nan("");
  // 128 steps per environment of a 1000-step task: the estimate is a whole episode's, not 128 steps'.
  const auto e = estimate_episode_cost(0, nan, nan, {}, 0.025, 1000, 128);
  EXPECT_DOUBLE_EQ(e.cost, 25.0);
  EXPECT_EQ(e.length, 1000.0);
  // Without a time limit, the rollout's steps per environment.
  const auto f = estimate_episode_cost(0, nan, nan, {}, 0.5, 0, 128);
  EXPECT_DOUBLE_EQ(f.cost, 64.0);
  EXPECT_EQ(f.length, 128.0);
}

TEST(CpoLineSearch, AnInfeasiblePolicyTakesAStepBackUnderTheBudgetThatCostsReward) {
  // c = 10 > 0: the step lowers the cost surrogate and the reward; it must be accepted.
  EXPECT_TRUE(cpo_accepts_step(0.005, 0.01, -0.3, -2.0, 10.0));
  // ... but not when it raises the cost, leaves the trust region or is not finite.
  EXPECT_FALSE(cpo_accepts_step(0.005, 0.01, 0.3, 0.1, 10.0));
  EXPECT_FALSE(cpo_accepts_step(0.02, 0.01, -0.3, -2.0, 10.0));
  EXPECT_FALSE(cpo_accepts_step(std::nan(""), 0.01, -0.3, -2.0, 10.0));
  EXPECT_FALSE(cpo_accepts_step(0.005, 0.01, std::nan(""), -2.0, 10.0));
  // On the budget (c = 0) the policy is not feasible either (OmniSafe: optim_case 1).
  EXPECT_TRUE(cpo_accepts_step(0.005, 0.01, -0.3, 0.0, 0.0));
}

TEST(CpoLineSearch, AFeasiblePolicyNeedsARewardThatDoesNotDecreaseAndMaySpendItsSlack) {
  // c = −5: up to 5 more cost per episode is allowed, a reward loss is not.
  EXPECT_TRUE(cpo_accepts_step(0.005, 0.01, 0.1, 4.0, -5.0));
  EXPECT_TRUE(cpo_accepts_step(0.005, 0.01, 0.0, 5.0, -5.0));
  EXPECT_FALSE(cpo_accepts_step(0.005, 0.01, -0.1, -1.0, -5.0));
  EXPECT_FALSE(cpo_accepts_step(0.005, 0.01, 0.1, 5.5, -5.0));
}

TEST(Cpo, ALockstepRolloutWithoutAFinishedEpisodeEstimatesWholeEpisodes) {
  // Two environments of 1000-step episodes, 128 steps each per rollout, a threshold that nearly
  // every step exceeds: no episode finishes in the first seven rollouts, and J_C must be about
  // 1000 (a whole episode's cost), not 128 (the rollout's steps per environment).
  auto c = test::tiny_config("pendulum", "cpo");
  c.env.max_episode_steps = 1000;
  c.env.cost_threshold = 1e-9;
  c.steps = 2048;
  auto& s = c.settings<CpoSettings>();
  s.schedule.rollout_steps = 256;
  s.schedule.num_envs = 2;
  auto algo = experiments::make_algorithm("cpo", c, torch::kCPU);
  for (int i = 0; i < 7; ++i) {
    const auto stats = algo->iterate();
    EXPECT_TRUE(std::isnan(stats.value("train_cost"))) << "iteration " << i;  // no finished episode
    EXPECT_GT(stats.value("episode_cost"), 950.0) << "iteration " << i;
    EXPECT_LE(stats.value("episode_cost"), 1000.0) << "iteration " << i;
  }
  // The eighth rollout ends both episodes: the estimate is their summed cost.
  const auto stats = algo->iterate();
  EXPECT_EQ(stats.value("episode_cost"), stats.value("train_cost"));
  EXPECT_GT(stats.value("train_cost"), 950.0);
}

TEST(Cpo, TheEpisodeEstimateSurvivesACheckpoint) {
  auto c = test::tiny_config("pendulum", "cpo");
  c.env.max_episode_steps = 1000;
  c.steps = 2048;
  auto a = experiments::make_algorithm("cpo", c, torch::kCPU);
  const double estimate = a->iterate().value("episode_cost");
  EXPECT_TRUE(std::isfinite(estimate));
  torch::serialize::OutputArchive out;
  a->save(out);
  std::ostringstream bytes;
  out.save_to(bytes);
  auto b = experiments::make_algorithm("cpo", c, torch::kCPU);
  torch::serialize::InputArchive in;
  std::istringstream read(bytes.str());
  in.load_from(read);
  b->load(in);
  // The restored episodes go on unfinished through the next rollout: the estimate carried over stands.
  const auto next = b->iterate();
  EXPECT_TRUE(std::isnan(next.value("train_cost")));
  EXPECT_EQ(next.value("episode_cost"), estimate);
}
