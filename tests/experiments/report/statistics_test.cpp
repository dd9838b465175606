// Reference values were computed independently: Student-t quantiles and tail probabilities with
// mpmath (40 digits, the t CDF as a regularized incomplete beta), bootstrap replicates with a Python
// re-implementation of std::mt19937_64, the rejection draw and numpy's linear percentile.

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cdm/core/error.h"
#include "experiments/report/statistics.h"
#include "tests/support/error_of.h"

using namespace cdm::experiments::report;
using cdm::InputError;
using cdm::test::error_of;
using ::testing::HasSubstr;

TEST(StatisticsSummary, MeanStdAndTInterval) {
  // 1..5: mean 3, s = √2.5; half-width t(0.975, 4) s/√5 with t(0.975, 4) = 2.77644510519779436.
  const Summary s = summarize({1, 2, 3, 4, 5});
  EXPECT_EQ(s.n, 5u);
  EXPECT_DOUBLE_EQ(s.mean, 3.0);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(2.5));
  const double half = 2.77644510519779436 * std::sqrt(2.5) / std::sqrt(5.0);
  EXPECT_NEAR(s.ci_low, 3.0 - half, 1e-12);
  EXPECT_NEAR(s.ci_high, 3.0 + half, 1e-12);
  EXPECT_NEAR(s.ci_high, 4.96324316147755770, 1e-12);
  // 90 %: t(0.95, 4) = 2.13184678632665032.
  const Summary s90 = summarize({5, 1, 4, 2, 3}, 0.90);
  EXPECT_NEAR(s90.ci_high - s90.mean, 1.50744331906232326, 1e-12);
}

TEST(StatisticsSummary, EightValues) {
  // 2,4,4,4,5,5,7,9: mean 5, s = √(32/7), t(0.975, 7) = 2.36462425159278534.
  const Summary s = summarize({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_NEAR(s.std, 2.13808993529939508, 1e-14);
  EXPECT_NEAR(s.ci_low, 3.21251208176378910, 1e-12);
  EXPECT_NEAR(s.ci_high, 6.78748791823621090, 1e-12);
}

TEST(StatisticsSummary, DegenerateSamples) {
  const Summary one = summarize({4.25});
  EXPECT_EQ(one.n, 1u);
  EXPECT_EQ(one.mean, 4.25);
  EXPECT_EQ(one.std, 0.0);
  EXPECT_EQ(one.ci_low, 4.25);
  EXPECT_EQ(one.ci_high, 4.25);
  // A constant sample: exactly its value, no spread (0.1 + 0.1 + 0.1 divided by 3 is not 0.1).
  const Summary constant = summarize({0.1, 0.1, 0.1});
  EXPECT_EQ(constant.mean, 0.1);
  EXPECT_EQ(constant.std, 0.0);
  EXPECT_EQ(constant.ci_low, 0.1);
  EXPECT_EQ(constant.ci_high, 0.1);
}

TEST(StatisticsSummary, BadInputThrows) {
  EXPECT_THAT(error_of([] { summarize({}); }), HasSubstr("empty"));
  EXPECT_THAT(error_of([] { summarize({1.0, std::nan("")}); }), HasSubstr("non-finite"));
  EXPECT_THAT(error_of([] { summarize({1.0, 2.0}, 1.0); }), HasSubstr("confidence"));
  EXPECT_THROW(summarize({1.0, 2.0}, 0.0), InputError);
  EXPECT_THROW(summarize({1.0, INFINITY}), InputError);
}

TEST(StatisticsWelch, TextbookExample) {
  // Wikipedia's "Welch's t-test", example 1: t = (m_a - m_b)/√(s_a²/n_a + s_b²/n_b) = -2.45535639828600449,
  // ν = (s_a²/n_a + s_b²/n_b)² / ((s_a²/n_a)²/(n_a - 1) + (s_b²/n_b)²/(n_b - 1)) = 24.9885292902314144,
  // p = 2 P(T_ν > |t|) = I_{ν/(ν + t²)}(ν/2, 1/2) = 0.0213780014628670599.
  const std::vector<double> a = {27.5, 21.0, 19.0, 23.6, 17.0, 17.9, 16.9, 20.1,
                                 21.9, 22.6, 23.1, 19.6, 19.0, 21.7, 21.4};
  const std::vector<double> b = {27.1, 22.0, 20.8, 23.4, 23.4, 23.5, 25.8, 22.0,
                                 24.8, 20.2, 21.9, 22.1, 22.9, 20.5, 24.4};
  EXPECT_NEAR(welch_p_value(a, b), 0.0213780014628670599, 1e-12);
  EXPECT_NEAR(welch_p_value(b, a), 0.0213780014628670599, 1e-12);
}

TEST(StatisticsWelch, UnequalSizes) {
  // {1..5} vs {2, 4, 6}: t = -0.738548945875996396, ν = 3.53284671532846715, p = 0.506214171652848080.
  EXPECT_NEAR(welch_p_value({1, 2, 3, 4, 5}, {2, 4, 6}), 0.506214171652848080, 1e-12);
  // One constant sample: ν = n_b - 1 = 3, t = 0.774596669241483377, p = 0.495025346059710970.
  EXPECT_NEAR(welch_p_value({3, 3, 3}, {1, 2, 3, 4}), 0.495025346059710970, 1e-12);
}

TEST(StatisticsWelch, EdgeCases) {
  EXPECT_EQ(welch_p_value({2, 2, 2}, {2, 2}), 1.0);
  EXPECT_EQ(welch_p_value({2, 2, 2}, {3, 3}), 0.0);
  EXPECT_EQ(welch_p_value({1, 2, 3}, {1, 2, 3}), 1.0);
  EXPECT_TRUE(std::isnan(welch_p_value({1.0}, {1, 2, 3})));
  EXPECT_TRUE(std::isnan(welch_p_value({1, 2, 3}, {})));
  EXPECT_THROW(welch_p_value({1, 2, NAN}, {1, 2, 3}), InputError);
  // Far apart (t ≈ 1e15 with ν ≈ 4, so p ≈ t⁻⁴): tiny, never negative or NaN.
  const double p = welch_p_value({0, 1e-9, 2e-9}, {1e6, 1e6 + 1e-9, 1e6 + 2e-9});
  EXPECT_GE(p, 0.0);
  EXPECT_LT(p, 1e-50);
}

TEST(StatisticsPaired, TextbookExample) {
  // d = a − b = (−0.5, 0.1, −0.4, −0.1, −0.6): mean −0.3, sd 0.29155, t = −2.3009 on 4 degrees of
  // freedom, two-sided p = 0.082857 (Simpson's rule on the t density, 4·10⁵ intervals).
  const std::vector<double> a{1, 2, 3, 4, 5}, b{1.5, 1.9, 3.4, 4.1, 5.6};
  EXPECT_NEAR(paired_t_p_value(a, b), 0.0828574, 1e-6);
  EXPECT_NEAR(paired_t_p_value(b, a), 0.0828574, 1e-6);
  // The same values unpaired: Welch's test sees the seeds' spread and finds nothing.
  EXPECT_GT(welch_p_value(a, b), 0.7);
}

TEST(StatisticsPaired, EdgeCasesAndErrors) {
  EXPECT_TRUE(std::isnan(paired_t_p_value({1.0}, {2.0})));
  EXPECT_EQ(paired_t_p_value({1, 2, 3}, {1, 2, 3}), 1.0);  // every difference 0
  EXPECT_EQ(paired_t_p_value({2, 3, 4}, {1, 2, 3}), 0.0);  // every difference 1
  EXPECT_THAT(error_of([] { paired_t_p_value({1, 2, 3}, {1, 2}); }), HasSubstr("equal length"));
  EXPECT_THAT(error_of([] { paired_t_p_value({1, NAN}, {1, 2}); }), HasSubstr("non-finite"));
}

TEST(StatisticsHolm, StepDownAdjustmentInTheInputsOrder) {
  // Sorted 0.005, 0.01, 0.03, 0.04 times 4, 3, 2, 1: 0.02, 0.03, 0.06, 0.04 → running maximum 0.06.
  const auto adj = holm_adjust({0.01, 0.04, 0.03, 0.005});
  ASSERT_EQ(adj.size(), 4u);
  EXPECT_NEAR(adj[0], 0.03, 1e-15);
  EXPECT_NEAR(adj[1], 0.06, 1e-15);
  EXPECT_NEAR(adj[2], 0.06, 1e-15);
  EXPECT_NEAR(adj[3], 0.02, 1e-15);
  // NaN is no test: it stays NaN and does not count in m; the adjustment never exceeds 1.
  const auto with_nan = holm_adjust({0.5, NAN, 0.6});
  EXPECT_EQ(with_nan[0], 1.0);
  EXPECT_TRUE(std::isnan(with_nan[1]));
  EXPECT_EQ(with_nan[2], 1.0);
  EXPECT_TRUE(holm_adjust({}).empty());
  EXPECT_THAT(error_of([] { holm_adjust({1.5}); }), HasSubstr("not in [0, 1]"));
}

TEST(StatisticsDetectable, PairedPowerFormula) {
  // (t_{0.975,4} + t_{0.8,4}) · 1 / √5 = (2.7764451 + 0.9409646) / 2.2360680 = 1.6624762.
  EXPECT_NEAR(detectable_difference(1.0, 5), 1.6624762, 1e-6);
  EXPECT_NEAR(detectable_difference(2.0, 5), 2 * 1.6624762, 2e-6);
  EXPECT_TRUE(std::isnan(detectable_difference(1.0, 1)));
}

TEST(StatisticsIqm, MatchesTrimMean) {
  EXPECT_DOUBLE_EQ(interquartile_mean({1, 2, 3, 4, 5, 6, 7, 8}), 4.5);                   // mean(3, 4, 5, 6)
  EXPECT_DOUBLE_EQ(interquartile_mean({7, 1, 3, 5, 9, 2, 8, 4, 6, 10}), 5.5);            // n = 10: mean(3..8)
  EXPECT_DOUBLE_EQ(interquartile_mean({7, 6, 5, 4, 3, 2, 1}), 4.0);                      // n = 7: mean(2..6)
  EXPECT_DOUBLE_EQ(interquartile_mean({100, -3, 1, 2, 1000}), (1.0 + 2.0 + 100.0) / 3);  // n = 5: one off each end
  EXPECT_DOUBLE_EQ(interquartile_mean({1, 2, 9}), 4.0);                                  // n = 3: nothing dropped
  EXPECT_DOUBLE_EQ(interquartile_mean({5}), 5.0);
  EXPECT_THAT(error_of([] { interquartile_mean({}); }), HasSubstr("empty"));
  EXPECT_THROW(interquartile_mean({1, NAN}), InputError);
}

TEST(StatisticsIqm, PoolsTasks) {
  // Pooled: -4, 0.5, 1, 2, 3, 7, 8, 10, 20; n = 9 drops 2 from each end: mean(1, 2, 3, 7, 8) = 4.2.
  EXPECT_DOUBLE_EQ(iqm_of_tasks({{1, 2, 3}, {10, 20}, {-4, 0.5, 7, 8}}), 4.2);
  EXPECT_THAT(error_of([] { iqm_of_tasks({}); }), HasSubstr("no tasks"));
  EXPECT_THAT(error_of([] { iqm_of_tasks({{1.0}, {}}); }), HasSubstr("task 1"));
}

TEST(StatisticsBootstrap, IndexDrawIsUnbiasedAndPortable) {
  // std::mt19937_64's output is fixed by the standard: the 10000th of the default seed.
  std::mt19937_64 standard;
  standard.discard(9999);
  EXPECT_EQ(standard(), 9981545732273789042ull);
  // 2^64 mod 3 = 1: a draw of 0 is rejected, the next one taken mod 3.
  std::vector<uint64_t> draws = {0, 5, 7};
  size_t next = 0;
  auto fake = [&] { return draws[next++]; };
  EXPECT_EQ(bootstrap_index(fake, 3), 2u);
  EXPECT_EQ(next, 2u);
  EXPECT_EQ(bootstrap_index(fake, 3), 1u);
  // n a power of two: nothing rejected.
  draws = {0};
  next = 0;
  EXPECT_EQ(bootstrap_index(fake, 8), 0u);
  std::mt19937_64 rng(1);
  for (int i = 0; i < 1000; ++i) EXPECT_LT(bootstrap_index(rng, 7), 7u);
}

TEST(StatisticsBootstrap, KnownReplicates) {
  // Seed 42, 7 replicates of the pooled IQM: 1.8, 3.8, 1.6, 4.4, 1.4, 2.9, 1.4; the 10th and 90th
  // percentiles (confidence 0.8) are 1.4 and 4.04.
  const ScoresPerTask scores = {{1, 2, 3}, {10, 20}, {-4, 0.5, 7, 8}};
  const Interval iv = stratified_bootstrap(scores, iqm_of_tasks, 7, 42, 0.8);
  EXPECT_DOUBLE_EQ(iv.point, 4.2);
  EXPECT_NEAR(iv.low, 1.4, 1e-12);
  EXPECT_NEAR(iv.high, 4.04, 1e-12);
}

TEST(StatisticsBootstrap, DeterministicAndContainsThePoint) {
  const ScoresPerTask scores = {{0.1, 0.5, 0.9, 0.3, 0.7}, {1.5, 2.5, 2.0}, {-1.0, 0.0, 1.0, 2.0}};
  const Interval a = stratified_bootstrap(scores, iqm_of_tasks, 2000, 7);
  const Interval b = stratified_bootstrap(scores, iqm_of_tasks, 2000, 7);
  EXPECT_EQ(a.point, b.point);
  EXPECT_EQ(a.low, b.low);
  EXPECT_EQ(a.high, b.high);
  EXPECT_DOUBLE_EQ(a.point, iqm_of_tasks(scores));
  EXPECT_LT(a.low, a.point);
  EXPECT_GT(a.high, a.point);
  const Interval c = stratified_bootstrap(scores, iqm_of_tasks, 2000, 8);
  EXPECT_TRUE(c.low != a.low || c.high != a.high);
  // A wider confidence gives a wider interval from the same replicates.
  const Interval wide = stratified_bootstrap(scores, iqm_of_tasks, 2000, 7, 0.99);
  EXPECT_LE(wide.low, a.low);
  EXPECT_GE(wide.high, a.high);
}

TEST(StatisticsBootstrap, ResamplesWithinTasks) {
  // Two tasks of constant scores: every replicate keeps each task's scores, so the per-task means
  // never mix and the statistic is the same on every replicate.
  const auto first_minus_second = [](const ScoresPerTask& s) { return s[0][0] - s[1].back(); };
  const Interval iv = stratified_bootstrap({{3, 3, 3}, {1, 1}}, first_minus_second, 500, 1);
  EXPECT_EQ(iv.point, 2.0);
  EXPECT_EQ(iv.low, 2.0);
  EXPECT_EQ(iv.high, 2.0);
  // The mean of {0, 1} resampled: 0, 0.5 or 1; the 95 % interval spans all of them.
  const auto mean_first = [](const ScoresPerTask& s) { return (s[0][0] + s[0][1]) / 2; };
  const Interval spread = stratified_bootstrap({{0, 1}}, mean_first, 4000, 3);
  EXPECT_EQ(spread.point, 0.5);
  EXPECT_EQ(spread.low, 0.0);
  EXPECT_EQ(spread.high, 1.0);
}

TEST(StatisticsBootstrap, CollapsesOnConstantData) {
  const ScoresPerTask scores = {{0.3, 0.3, 0.3}, {0.3, 0.3}};
  const Interval iv = stratified_bootstrap(scores, iqm_of_tasks, 300, 11);
  EXPECT_EQ(iv.point, 0.3);
  EXPECT_EQ(iv.low, 0.3);
  EXPECT_EQ(iv.high, 0.3);
}

TEST(StatisticsBootstrap, BadInputThrows) {
  EXPECT_THAT(error_of([] { stratified_bootstrap({}, iqm_of_tasks, 10, 0); }), HasSubstr("no tasks"));
  EXPECT_THAT(error_of([] { stratified_bootstrap({{1.0}, {}}, iqm_of_tasks, 10, 0); }), HasSubstr("no runs"));
  EXPECT_THAT(error_of([] { stratified_bootstrap({{1.0}}, iqm_of_tasks, 0, 0); }), HasSubstr("replicate"));
  EXPECT_THAT(error_of([] { stratified_bootstrap({{1.0}}, iqm_of_tasks, 10, 0, 1.5); }), HasSubstr("confidence"));
  const auto nan_statistic = [](const ScoresPerTask&) { return std::nan(""); };
  EXPECT_THAT(error_of([&] { stratified_bootstrap({{1.0}}, nan_statistic, 10, 0); }), HasSubstr("not finite"));
}

TEST(StatisticsImprovement, CountsPairs) {
  // Task 1: x = {1, 2, 3} over y = {2, 5}: (0 + ½ + 1) / 6 = 0.25. Task 2: x = {4, 6} over
  // y = {1, 5, 7}: (1 + 2) / 6 = 0.5. Mean 0.375.
  const ScoresPerTask x = {{1, 2, 3}, {4, 6}};
  const ScoresPerTask y = {{2, 5}, {1, 5, 7}};
  EXPECT_DOUBLE_EQ(probability_of_improvement(x, y), 0.375);
  EXPECT_DOUBLE_EQ(probability_of_improvement(y, x), 0.625);
  EXPECT_DOUBLE_EQ(probability_of_improvement({{5, 6}}, {{1, 2, 3}}), 1.0);  // disjoint
  EXPECT_DOUBLE_EQ(probability_of_improvement({{1, 2, 3}}, {{5, 6}}), 0.0);
  EXPECT_DOUBLE_EQ(probability_of_improvement({{2, 2}}, {{2, 2, 2}}), 0.5);     // all ties
  EXPECT_DOUBLE_EQ(probability_of_improvement({{1, 4, 2}}, {{1, 4, 2}}), 0.5);  // identical (rliable: 0.5)
}

TEST(StatisticsImprovement, Symmetric) {
  std::mt19937_64 rng(5);
  ScoresPerTask x(4), y(4);
  for (size_t t = 0; t < 4; ++t) {
    for (size_t r = 0; r < 3 + t; ++r) x[t].push_back(static_cast<double>(rng() % 10));
    for (size_t r = 0; r < 6 - t; ++r) y[t].push_back(static_cast<double>(rng() % 10));
  }
  EXPECT_NEAR(probability_of_improvement(x, y) + probability_of_improvement(y, x), 1.0, 1e-15);
}

TEST(StatisticsImprovement, Interval) {
  // Seed 7, 9 replicates (x then y redrawn, task by task): 0.25, 1/3, 0.5, 11/24, 5/12, 5/6, 1/6,
  // 7/12, 1/3; the 2.5th and 97.5th percentiles are 0.183333... and 0.783333....
  const ScoresPerTask x = {{1, 2, 3}, {4, 6}};
  const ScoresPerTask y = {{2, 5}, {1, 5, 7}};
  const Interval iv = probability_of_improvement_interval(x, y, 9, 7);
  EXPECT_DOUBLE_EQ(iv.point, 0.375);
  EXPECT_NEAR(iv.low, 0.18333333333333332, 1e-12);
  EXPECT_NEAR(iv.high, 0.7833333333333332, 1e-12);
  const Interval again = probability_of_improvement_interval(x, y, 9, 7);
  EXPECT_EQ(again.low, iv.low);
  EXPECT_EQ(again.high, iv.high);
  const Interval disjoint = probability_of_improvement_interval({{5, 6}, {9, 9}}, {{1, 2, 3}, {0}}, 200, 2);
  EXPECT_EQ(disjoint.point, 1.0);
  EXPECT_EQ(disjoint.low, 1.0);
  EXPECT_EQ(disjoint.high, 1.0);
}

TEST(StatisticsImprovement, BadInputThrows) {
  EXPECT_THAT(error_of([] { probability_of_improvement({{1.0}}, {{1.0}, {2.0}}); }), HasSubstr("same tasks"));
  EXPECT_THAT(error_of([] { probability_of_improvement({{1.0}}, {{}}); }), HasSubstr("no runs"));
  EXPECT_THAT(error_of([] { probability_of_improvement({}, {}); }), HasSubstr("no tasks"));
  EXPECT_THROW(probability_of_improvement({{1.0, NAN}}, {{1.0}}), InputError);
  EXPECT_THROW(probability_of_improvement_interval({{1.0}}, {{1.0}}, 0, 1), InputError);
  EXPECT_THROW(probability_of_improvement_interval({{1.0}}, {{1.0}, {1.0}}, 10, 1), InputError);
}

TEST(StatisticsProfile, FractionAboveAveragedOverTasks) {
  // Task 1: {1, 2, 3, 4}, task 2: {10, 20}; fractions > τ averaged over the two tasks.
  const ScoresPerTask scores = {{1, 2, 3, 4}, {10, 20}};
  const std::vector<double> profile = performance_profile(scores, {0, 1, 2.5, 4, 15, 20, 25});
  EXPECT_THAT(profile, ::testing::ElementsAre(1.0, 0.875, 0.75, 0.5, 0.25, 0.0, 0.0));
  EXPECT_TRUE(performance_profile(scores, {}).empty());
  EXPECT_THAT(error_of([&] { performance_profile(scores, {1.0, NAN}); }), HasSubstr("NaN"));
  EXPECT_THROW(performance_profile({}, {1.0}), InputError);
}

TEST(StatisticsProfile, MonotoneFromOneToZero) {
  const ScoresPerTask scores = {{0.2, 0.9, 0.4, 0.4}, {0.1, 0.7}, {0.5, 0.6, 0.3}};
  const std::vector<double> taus = linspace(-0.5, 1.5, 81);
  const std::vector<double> profile = performance_profile(scores, taus);
  ASSERT_EQ(profile.size(), taus.size());
  for (size_t i = 0; i < taus.size(); ++i) {
    if (taus[i] < 0.1) {
      EXPECT_EQ(profile[i], 1.0) << taus[i];
    }
    if (taus[i] >= 0.9) {
      EXPECT_EQ(profile[i], 0.0) << taus[i];
    }
    if (i > 0) {
      EXPECT_LE(profile[i], profile[i - 1]) << taus[i];
    }
  }
  EXPECT_EQ(performance_profile(scores, {0.9})[0], 0.0);  // at the maximum
}

TEST(StatisticsProfile, Linspace) {
  EXPECT_THAT(linspace(0, 1, 5), ::testing::ElementsAre(0.0, 0.25, 0.5, 0.75, 1.0));
  EXPECT_THAT(linspace(2, -2, 3), ::testing::ElementsAre(2.0, 0.0, -2.0));
  EXPECT_THAT(linspace(3, 7, 1), ::testing::ElementsAre(3.0));
  EXPECT_TRUE(linspace(3, 7, 0).empty());
  const std::vector<double> v = linspace(0.1, 0.7, 7);
  EXPECT_EQ(v.front(), 0.1);
  EXPECT_EQ(v.back(), 0.7);
  EXPECT_THAT(error_of([] { linspace(0, 1, -1); }), HasSubstr("count"));
  EXPECT_THROW(linspace(0, INFINITY, 3), InputError);
}

TEST(StatisticsNormalizedScore, RandomToReference) {
  EXPECT_DOUBLE_EQ(normalized_score(-200, -1200, -200), 1.0);
  EXPECT_DOUBLE_EQ(normalized_score(-1200, -1200, -200), 0.0);
  EXPECT_DOUBLE_EQ(normalized_score(-700, -1200, -200), 0.5);
  EXPECT_DOUBLE_EQ(normalized_score(300, -1200, -200), 1.5);
  EXPECT_THAT(error_of([] { normalized_score(1, 2, 2); }), HasSubstr("equals the random score"));
  EXPECT_THROW(normalized_score(NAN, 0, 1), InputError);
}
