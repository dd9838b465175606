// The CEM planner on objectives with known optima.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "baselines/pets/cem_planner.h"

using namespace cdm;
using baselines::CemConfig;
using baselines::CemPlanner;

namespace {

CemConfig cem(int horizon, int population, int iterations, double alpha = 0.1) {
  CemConfig c;
  c.horizon = horizon;
  c.population = population;
  c.iterations = iterations;
  c.alpha = alpha;
  c.elite_ratio = 0.1;
  return c;
}

}  // namespace

TEST(CemPlanner, TruncatedNormalSamplesStayWithinTwoSigma) {
  torch::manual_seed(0);
  const auto x = CemPlanner::truncated_normal({20000}, torch::TensorOptions().dtype(torch::kFloat));
  EXPECT_LE(x.abs().max().item<double>(), 2.0);
  // The standard normal truncated at ±2 has variance 1 − 4φ(2)/(2Φ(2) − 1) ≈ 0.7737.
  EXPECT_NEAR(x.var().item<double>(), 0.7737, 0.03);
}

TEST(CemPlanner, FindsTheOptimumOfAQuadraticInsideTheBox) {
  torch::manual_seed(1);
  // Two action dims in [−1, 2] × [−2, 2]; the best sequence is a_t = (0.5, −0.3 + 0.1 t).
  CemPlanner planner(cem(4, 400, 12), {-1.0, -2.0}, {2.0, 2.0}, torch::kCPU);
  auto target = torch::stack({torch::full({4}, 0.5), torch::arange(4) * 0.1 - 0.3}, 1).to(torch::kFloat);
  int calls = 0;
  const auto first = planner.plan([&](const torch::Tensor& seq) {
    ++calls;
    EXPECT_EQ(seq.sizes(), (std::vector<int64_t>{400, 4, 2}));
    EXPECT_TRUE(seq.ge(torch::tensor({-1.0f, -2.0f})).all().item<bool>());
    EXPECT_TRUE(seq.le(torch::tensor({2.0f, 2.0f})).all().item<bool>());
    return -(seq - target).square().sum({1, 2});
  });
  EXPECT_EQ(calls, 12);
  EXPECT_TRUE(torch::allclose(planner.last_solution(), target, 0, 0.05)) << planner.last_solution();
  EXPECT_NEAR(first[0].item<double>(), 0.5, 0.05);
  EXPECT_NEAR(first[1].item<double>(), -0.3, 0.05);
  EXPECT_LE(planner.last_best_value(), 0.0);
}

TEST(CemPlanner, AnOptimumOutsideTheBoxEndsAtItsEdge) {
  torch::manual_seed(2);
  CemPlanner planner(cem(3, 300, 10), {-1.0}, {1.0}, torch::kCPU);
  const auto a = planner.plan([](const torch::Tensor& seq) { return seq.sum({1, 2}); });  // more is better
  EXPECT_GT(a[0].item<double>(), 0.9);
  EXPECT_LE(a[0].item<double>(), 1.0);
}

TEST(CemPlanner, WarmStartsFromTheShiftedSolution) {
  torch::manual_seed(3);
  CemPlanner solver(cem(3, 400, 15), {-1.0}, {1.0}, torch::kCPU);
  const auto target = torch::tensor({0.6f, -0.4f, 0.2f}).view({3, 1});
  auto quadratic = [&](const torch::Tensor& seq) { return -(seq - target).square().sum({1, 2}); };
  // After construction the warm start is the box's centre.
  EXPECT_TRUE(torch::equal(solver.warm_start(), torch::zeros({3, 1})));
  EXPECT_NEAR(solver.plan(quadratic)[0].item<double>(), 0.6, 0.05);
  // The next warm start is the solution shifted by one step, the last step at the centre.
  const auto solution = solver.last_solution();
  EXPECT_TRUE(torch::allclose(solution, target, 0, 0.05)) << solution;
  EXPECT_TRUE(torch::equal(solver.warm_start().slice(0, 0, 2), solution.slice(0, 1, 3)));
  EXPECT_EQ(solver.warm_start()[2][0].item<float>(), 0.0f);
  // A planner whose mean barely moves in its one round (α close to 1) plans the warm start's first
  // step: the second plan begins from (−0.4, 0.2, 0), not from the centre.
  CemPlanner follower(cem(3, 50, 1, 0.999999), {-1.0}, {1.0}, torch::kCPU);
  follower.set_warm_start(solver.warm_start());
  auto flat = [](const torch::Tensor& seq) { return torch::zeros({seq.size(0)}); };
  EXPECT_NEAR(follower.plan(flat)[0].item<double>(), -0.4, 0.05);
  // That plan's own shift: (0.2, 0, 0).
  EXPECT_NEAR(follower.warm_start()[0][0].item<double>(), 0.2, 0.05);
  // reset() forgets it: the next plan starts at the centre again.
  follower.reset();
  EXPECT_TRUE(torch::equal(follower.warm_start(), torch::zeros({3, 1})));
  EXPECT_NEAR(follower.plan(flat)[0].item<double>(), 0.0, 1e-3);
}

TEST(CemPlanner, ANanValueNeverMakesAnElite) {
  torch::manual_seed(4);
  CemPlanner planner(cem(2, 100, 5), {-1.0}, {1.0}, torch::kCPU);
  const auto a = planner.plan([](const torch::Tensor& seq) {
    const auto first = seq.select(1, 0).squeeze(-1);
    // NaN for every positive first action: the plan ends negative.
    return torch::where(first.gt(0), torch::full_like(first, std::nan("")), -first.square());
  });
  EXPECT_LE(a[0].item<double>(), 0.05);
}
