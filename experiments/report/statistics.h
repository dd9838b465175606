#pragma once
// Statistics of `cdm report`: summaries of the runs of one configuration, Welch's and the paired
// t-test, the Holm–Bonferroni correction, the difference a paired test can detect, and the
// aggregate metrics of rliable (Agarwal et al. 2021) with stratified-bootstrap intervals.
// Every sample value must be finite: a NaN or an infinity throws cdm::InputError, as does any other
// bad input, with a message saying what is wrong.
// Scores per task: the outer vector is the task (environment), the inner one its runs (seeds); tasks
// may have different run counts, but none may be empty.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <vector>

namespace cdm::experiments::report {

using ScoresPerTask = std::vector<std::vector<double>>;

// Mean, sample standard deviation and t-interval of the mean of a sample.
struct Summary {
  size_t n = 0;
  double mean = 0.0;
  double std = 0.0;      // sample standard deviation (divisor n - 1); 0 when n == 1
  double ci_low = 0.0;   // two-sided Student-t interval of the mean at the confidence asked;
  double ci_high = 0.0;  // equal to the mean when n == 1
};

// The summary of `x` (not empty); `confidence` in (0, 1). The interval is mean ∓ t s/√n with t the
// (1 + confidence)/2 quantile of Student's t with n - 1 degrees of freedom.
Summary summarize(const std::vector<double>& x, double confidence = 0.95);

// Two-sided p-value of Welch's unequal-variance t-test of equal means, with the Welch–Satterthwaite
// degrees of freedom. NaN (no test) when either sample has fewer than 2 values; when both samples
// are constant it is 1 if their means are equal and 0 otherwise.
double welch_p_value(const std::vector<double>& a, const std::vector<double>& b);

// Two-sided p-value of the paired t-test of equal means of matched samples (a[i] and b[i] from the
// same seed): the one-sample t-test of the differences a[i] − b[i], n − 1 degrees of freedom. The
// samples must be equally long. NaN with fewer than 2 pairs; when every difference is the same it is
// 1 if that difference is 0 and 0 otherwise.
double paired_t_p_value(const std::vector<double>& a, const std::vector<double>& b);

// Holm–Bonferroni step-down adjustment of a family of p-values (NaN entries are not tests and stay
// NaN): sorted ascending p_(1) ≤ … ≤ p_(m), adjusted p_(i) = max_{j ≤ i} min(1, (m − j + 1) p_(j)),
// returned in the input's order. A difference is significant at level α when its adjusted p < α.
std::vector<double> holm_adjust(const std::vector<double>& p_values);

// The smallest true mean difference that a two-sided paired t-test at level `alpha` detects with
// probability `power`, for n pairs whose differences have sample standard deviation `sd`:
// (t_{1−α/2, n−1} + t_{power, n−1}) · sd / √n (the usual normal-approximation form with Student's
// quantiles). NaN with fewer than 2 pairs.
double detectable_difference(double sd, size_t n, double alpha = 0.05, double power = 0.8);

// One method's values against the reference's on the seeds both have: the differences (mine −
// theirs) summarised, the paired t-test and the difference it would detect (NaN without pairs;
// `difference.n` = 0 without any pair).
struct SeedComparison {
  size_t pairs = 0;
  Summary difference{0, NAN, NAN, NAN, NAN};
  double p = NAN, detectable = NAN;
};
SeedComparison compare_by_seed(const std::map<uint64_t, double>& mine, const std::map<uint64_t, double>& theirs);


// Interquartile mean of `x` (not empty), as rliable and scipy.stats.trim_mean(x, 0.25): sorted,
// floor(n/4) values dropped from each end, mean of the rest.
double interquartile_mean(std::vector<double> x);

// Interquartile mean of every run of every task, pooled (rliable's aggregate_iqm).
double iqm_of_tasks(const ScoresPerTask& scores_per_task);

// A point estimate and its interval.
struct Interval {
  double point = 0.0;
  double low = 0.0;
  double high = 0.0;
};

// A statistic of scores per task, such as iqm_of_tasks.
using TaskStatistic = std::function<double(const ScoresPerTask&)>;

// rliable's get_interval_estimates with StratifiedBootstrap and the percentile method: `point` is
// `statistic` of the scores; each of `reps` (≥ 1) replicates redraws, within each task, as many runs
// as it has, with replacement, and applies `statistic`; low and high are the (1 - confidence)/2 and
// (1 + confidence)/2 percentiles of the replicates (linear interpolation, numpy's default). The
// statistic must return a finite value. Deterministic: the same seed gives the same interval on
// every platform (draws in the order replicate, task, run; see bootstrap_index).
Interval stratified_bootstrap(const ScoresPerTask& scores_per_task, const TaskStatistic& statistic, int reps,
                              uint64_t seed, double confidence = 0.95);

// rliable's probability_of_improvement: the mean over tasks of P(X > Y), where per task
// P = (1/(n m)) Σ_i Σ_j ([x_i > y_j] + ½ [x_i = y_j]) (the Mann–Whitney U over n m) for the n runs of
// x and the m runs of y on it. Both must hold the same number of tasks. P(x > y) + P(y > x) = 1.
double probability_of_improvement(const ScoresPerTask& x_per_task, const ScoresPerTask& y_per_task);

// probability_of_improvement with a stratified-bootstrap percentile interval as
// stratified_bootstrap's: each replicate redraws the runs of x, then those of y, independently,
// within each task.
Interval probability_of_improvement_interval(const ScoresPerTask& x_per_task, const ScoresPerTask& y_per_task, int reps,
                                             uint64_t seed, double confidence = 0.95);

// rliable's run-score distribution (create_performance_profile): for each τ of `taus` (none NaN), the
// fraction of runs whose score is > τ, averaged over tasks (the mean over tasks of the fraction of
// each task's runs).
std::vector<double> performance_profile(const ScoresPerTask& scores_per_task, const std::vector<double>& taus);

// `n` (≥ 0) evenly spaced values from `lo` to `hi`, both included (numpy.linspace; {lo} when n == 1).
std::vector<double> linspace(double lo, double hi, int n);

// (value - random_score) / (reference_score - random_score); the two scores must differ.
double normalized_score(double value, double random_score, double reference_score);

// The run index the bootstrap draws: uniform in [0, n), n > 0, from 64-bit draws of `rng`
// (std::mt19937_64, whose output the C++ standard fixes) by rejection: a draw below 2^64 mod n is
// redrawn, any other is taken mod n. Unbiased, and identical with every standard library.
template <class Rng>
size_t bootstrap_index(Rng& rng, size_t n) {
  const uint64_t m = n;
  const uint64_t threshold = (0 - m) % m;  // 2^64 mod n
  uint64_t r = rng();
  while (r < threshold) r = rng();
  return static_cast<size_t>(r % m);
}

}  // namespace cdm::experiments::report
