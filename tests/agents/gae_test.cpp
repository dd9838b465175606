// GAE against hand-computed sequences: a terminated step's successor has value 0, a truncated one
// bootstraps from V of its final observation; the rollout's end cuts the recursion.

#include <gtest/gtest.h>

#include "cdm/agents/gae.h"

using cdm::agents::gae;

TEST(Gae, MatchesHandComputedSequencesWithTerminalAndTruncatedEnds) {
  const double g = 0.9, l = 0.8;
  // Three environments over four steps: no end, a termination at t = 1, a truncation at t = 1.
  const auto rewards = torch::tensor({1.0, 2.0, 3.0, 4.0}).unsqueeze(1).repeat({1, 3});
  const auto values = torch::full({4, 3}, 0.5);
  const auto next_values = torch::tensor({0.6, 0.7, 0.8, 0.9}).unsqueeze(1).repeat({1, 3});
  auto terminated = torch::zeros({4, 3}), ends = torch::zeros({4, 3});
  terminated[1][1] = 1;
  ends[1][1] = 1;
  ends[1][2] = 1;
  const auto a = gae(rewards, values, next_values, terminated, ends, g, l);
  ASSERT_EQ(a.sizes(), (std::vector<int64_t>{4, 3}));
  const double d0 = 1 + g * 0.6 - 0.5, d1 = 2 + g * 0.7 - 0.5, d2 = 3 + g * 0.8 - 0.5, d3 = 4 + g * 0.9 - 0.5;
  const double a3 = d3, a2 = d2 + g * l * a3;
  // No end: the full recursion.
  const double a1 = d1 + g * l * a2, a0 = d0 + g * l * a1;
  EXPECT_NEAR(a[3][0].item<double>(), a3, 1e-5);
  EXPECT_NEAR(a[2][0].item<double>(), a2, 1e-5);
  EXPECT_NEAR(a[1][0].item<double>(), a1, 1e-5);
  EXPECT_NEAR(a[0][0].item<double>(), a0, 1e-5);
  // Terminated at t = 1: δ₁ = r₁ − V(s₁) and nothing flows back across it.
  const double t1 = 2 - 0.5;
  EXPECT_NEAR(a[1][1].item<double>(), t1, 1e-5);
  EXPECT_NEAR(a[0][1].item<double>(), d0 + g * l * t1, 1e-5);
  EXPECT_NEAR(a[2][1].item<double>(), a2, 1e-5);
  // Truncated at t = 1: δ₁ bootstraps from V of the final observation, still cut.
  EXPECT_NEAR(a[1][2].item<double>(), d1, 1e-5);
  EXPECT_NEAR(a[0][2].item<double>(), d0 + g * l * d1, 1e-5);
  EXPECT_NE(a[1][1].item<double>(), a[1][2].item<double>());
}

TEST(Gae, LambdaOneGivesDiscountedReturnsMinusValues) {
  const auto r = torch::ones({3, 1});
  const auto zeros = torch::zeros({3, 1});
  auto term = torch::zeros({3, 1});
  term[2][0] = 1;
  const auto a = gae(r, zeros, zeros, term, term, 0.5, 1.0);
  EXPECT_NEAR(a[0][0].item<double>(), 1 + 0.5 + 0.25, 1e-6);
  EXPECT_NEAR(a[1][0].item<double>(), 1 + 0.5, 1e-6);
  EXPECT_NEAR(a[2][0].item<double>(), 1, 1e-6);
}

TEST(Gae, RejectsMismatchedShapes) {
  EXPECT_THROW(gae(torch::zeros({3, 2}), torch::zeros({3, 1}), torch::zeros({3, 2}), torch::zeros({3, 2}),
                   torch::zeros({3, 2}), 0.9, 0.9),
               std::exception);
}
