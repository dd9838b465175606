#include "experiments/report/statistics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <boost/math/distributions/students_t.hpp>
#include <fmt/format.h>

#include "cdm/core/error.h"

namespace cdm::experiments::report {
namespace {

// Throws unless every value of `x` is finite; `what` names the sample.
void require_finite(const std::vector<double>& x, const std::string& what) {
  for (size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) {
      throw InputError(fmt::format("{} holds a non-finite value ({}) at index {}", what, x[i], i));
    }
  }
}

// Throws unless `scores` has at least one task, each with at least one run, all finite.
void require_tasks(const ScoresPerTask& scores, const std::string& what) {
  if (scores.empty()) throw InputError(what + " has no tasks");
  for (size_t t = 0; t < scores.size(); ++t) {
    if (scores[t].empty()) throw InputError(fmt::format("{} has no runs for task {}", what, t));
    require_finite(scores[t], fmt::format("{}, task {},", what, t));
  }
}

void require_confidence(double confidence) {
  if (!(confidence > 0.0 && confidence < 1.0)) {
    throw InputError(fmt::format("the confidence level must be in (0, 1), got {}", confidence));
  }
}

void require_reps(int reps) {
  if (reps < 1) throw InputError(fmt::format("the bootstrap needs at least 1 replicate, got {}", reps));
}

// Mean and sample variance (divisor n - 1; 0 when n == 1) of a non-empty sample. A constant sample
// has exactly its value as mean and variance 0 (a sum of copies divided by n may be off by rounding).
struct Moments {
  double mean = 0.0;
  double var = 0.0;
};
Moments moments(const std::vector<double>& x) {
  const auto [lo, hi] = std::minmax_element(x.begin(), x.end());
  if (*lo == *hi) return {*lo, 0.0};
  double sum = 0.0;
  for (double v : x) sum += v;
  const double mean = sum / static_cast<double>(x.size());
  double ss = 0.0;
  for (double v : x) ss += (v - mean) * (v - mean);
  return {mean, ss / static_cast<double>(x.size() - 1)};
}

// The q-quantile (q in [0, 1]) of `sorted` (ascending, not empty), interpolated linearly between
// order statistics (numpy.percentile's default: position q (N - 1)).
double quantile_sorted(const std::vector<double>& sorted, double q) {
  const double h = q * static_cast<double>(sorted.size() - 1);
  const size_t i = static_cast<size_t>(std::floor(h));
  if (i + 1 >= sorted.size()) return sorted.back();
  return sorted[i] + (h - static_cast<double>(i)) * (sorted[i + 1] - sorted[i]);
}

// One stratified resample of `scores` into `out` (same shape), task by task, run by run.
void resample(const ScoresPerTask& scores, std::mt19937_64& rng, ScoresPerTask& out) {
  for (size_t t = 0; t < scores.size(); ++t) {
    const size_t n = scores[t].size();
    for (size_t r = 0; r < n; ++r) out[t][r] = scores[t][bootstrap_index(rng, n)];
  }
}

// The percentile interval of `replicates` around `point`.
Interval percentile_interval(double point, std::vector<double> replicates, double confidence) {
  std::sort(replicates.begin(), replicates.end());
  const double alpha = 1.0 - confidence;
  return {point, quantile_sorted(replicates, alpha / 2.0), quantile_sorted(replicates, 1.0 - alpha / 2.0)};
}

void require_finite_statistic(double value, int rep) {
  if (std::isfinite(value)) return;
  if (rep < 0) throw InputError(fmt::format("the bootstrap statistic is not finite on the scores ({})", value));
  throw InputError(fmt::format("the bootstrap statistic is not finite ({}) on replicate {}", value, rep));
}

// P(X > Y) on one task: (#{x_i > y_j} + ½ #{x_i = y_j}) / (n m), counted in halves so the sum is exact.
double task_improvement(const std::vector<double>& x, std::vector<double> y) {
  std::sort(y.begin(), y.end());
  uint64_t halves = 0;
  for (double v : x) {
    const auto [eq_begin, eq_end] = std::equal_range(y.begin(), y.end(), v);
    halves += 2 * static_cast<uint64_t>(eq_begin - y.begin()) + static_cast<uint64_t>(eq_end - eq_begin);
  }
  return static_cast<double>(halves) / (2.0 * static_cast<double>(x.size()) * static_cast<double>(y.size()));
}

double improvement_unchecked(const ScoresPerTask& x, const ScoresPerTask& y) {
  double sum = 0.0;
  for (size_t t = 0; t < x.size(); ++t) sum += task_improvement(x[t], y[t]);
  return sum / static_cast<double>(x.size());
}

void require_same_tasks(const ScoresPerTask& x, const ScoresPerTask& y) {
  require_tasks(x, "x");
  require_tasks(y, "y");
  if (x.size() != y.size()) {
    throw InputError(fmt::format("x has {} tasks but y has {}: they must hold the same tasks", x.size(), y.size()));
  }
}

}  // namespace

Summary summarize(const std::vector<double>& x, double confidence) {
  if (x.empty()) throw InputError("cannot summarize an empty sample");
  require_finite(x, "the sample");
  require_confidence(confidence);
  const Moments m = moments(x);
  Summary s;
  s.n = x.size();
  s.mean = m.mean;
  s.std = std::sqrt(m.var);
  s.ci_low = s.ci_high = m.mean;
  if (s.n >= 2 && m.var > 0.0) {
    const boost::math::students_t dist(static_cast<double>(s.n - 1));
    const double t = boost::math::quantile(dist, 0.5 + confidence / 2.0);
    const double half = t * s.std / std::sqrt(static_cast<double>(s.n));
    s.ci_low = m.mean - half;
    s.ci_high = m.mean + half;
  }
  return s;
}

double welch_p_value(const std::vector<double>& a, const std::vector<double>& b) {
  require_finite(a, "the first sample");
  require_finite(b, "the second sample");
  if (a.size() < 2 || b.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  const Moments ma = moments(a), mb = moments(b);
  const double va = ma.var / static_cast<double>(a.size());  // squared standard errors
  const double vb = mb.var / static_cast<double>(b.size());
  const double se2 = va + vb;
  if (!(se2 > 0.0)) return ma.mean == mb.mean ? 1.0 : 0.0;
  const double t = (ma.mean - mb.mean) / std::sqrt(se2);
  if (!std::isfinite(t)) return 0.0;
  // Welch–Satterthwaite: se2² / (va²/(na - 1) + vb²/(nb - 1)), in shares of se2 so that tiny
  // variances do not underflow.
  const double sa = va / se2, sb = vb / se2;
  const double dof = 1.0 / (sa * sa / static_cast<double>(a.size() - 1) + sb * sb / static_cast<double>(b.size() - 1));
  const boost::math::students_t dist(dof);
  return std::min(1.0, 2.0 * boost::math::cdf(boost::math::complement(dist, std::fabs(t))));
}

double paired_t_p_value(const std::vector<double>& a, const std::vector<double>& b) {
  require_finite(a, "the first sample");
  require_finite(b, "the second sample");
  if (a.size() != b.size()) {
    throw InputError(fmt::format("a paired test needs samples of equal length, got {} and {}", a.size(), b.size()));
  }
  if (a.size() < 2) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> d(a.size());
  for (size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  const Moments m = moments(d);
  if (!(m.var > 0.0)) return m.mean == 0.0 ? 1.0 : 0.0;
  const double n = static_cast<double>(d.size());
  const double t = m.mean / std::sqrt(m.var / n);
  if (!std::isfinite(t)) return 0.0;
  const boost::math::students_t dist(n - 1.0);
  return std::min(1.0, 2.0 * boost::math::cdf(boost::math::complement(dist, std::fabs(t))));
}

std::vector<double> holm_adjust(const std::vector<double>& p_values) {
  std::vector<size_t> order;
  for (size_t i = 0; i < p_values.size(); ++i) {
    const double p = p_values[i];
    if (std::isnan(p)) continue;
    if (!(p >= 0.0 && p <= 1.0)) throw InputError(fmt::format("p-value {} at index {} is not in [0, 1]", p, i));
    order.push_back(i);
  }
  std::stable_sort(order.begin(), order.end(), [&](size_t x, size_t y) { return p_values[x] < p_values[y]; });
  std::vector<double> out(p_values.size(), std::numeric_limits<double>::quiet_NaN());
  const double m = static_cast<double>(order.size());
  double running = 0.0;
  for (size_t k = 0; k < order.size(); ++k) {
    running = std::max(running, std::min(1.0, (m - static_cast<double>(k)) * p_values[order[k]]));
    out[order[k]] = running;
  }
  return out;
}

double detectable_difference(double sd, size_t n, double alpha, double power) {
  if (n < 2 || !std::isfinite(sd)) return std::numeric_limits<double>::quiet_NaN();
  if (!(alpha > 0.0 && alpha < 1.0) || !(power > 0.0 && power < 1.0)) {
    throw InputError(fmt::format("detectable_difference needs alpha and power in (0, 1), got {} and {}", alpha, power));
  }
  const boost::math::students_t dist(static_cast<double>(n - 1));
  const double t = boost::math::quantile(dist, 1.0 - alpha / 2.0) + boost::math::quantile(dist, power);
  return t * sd / std::sqrt(static_cast<double>(n));
}

double interquartile_mean(std::vector<double> x) {
  if (x.empty()) throw InputError("the interquartile mean of an empty sample is undefined");
  require_finite(x, "the sample");
  std::sort(x.begin(), x.end());
  const size_t cut = x.size() / 4;
  double sum = 0.0;
  for (size_t i = cut; i < x.size() - cut; ++i) sum += x[i];
  return sum / static_cast<double>(x.size() - 2 * cut);
}

double iqm_of_tasks(const ScoresPerTask& scores_per_task) {
  require_tasks(scores_per_task, "the scores");
  std::vector<double> pooled;
  for (const auto& task : scores_per_task) pooled.insert(pooled.end(), task.begin(), task.end());
  return interquartile_mean(std::move(pooled));
}

Interval stratified_bootstrap(const ScoresPerTask& scores_per_task, const TaskStatistic& statistic, int reps,
                              uint64_t seed, double confidence) {
  require_tasks(scores_per_task, "the scores");
  require_reps(reps);
  require_confidence(confidence);
  const double point = statistic(scores_per_task);
  require_finite_statistic(point, -1);
  std::mt19937_64 rng(seed);
  ScoresPerTask sample = scores_per_task;
  std::vector<double> replicates(static_cast<size_t>(reps));
  for (int rep = 0; rep < reps; ++rep) {
    resample(scores_per_task, rng, sample);
    replicates[static_cast<size_t>(rep)] = statistic(sample);
    require_finite_statistic(replicates[static_cast<size_t>(rep)], rep);
  }
  return percentile_interval(point, std::move(replicates), confidence);
}

double probability_of_improvement(const ScoresPerTask& x_per_task, const ScoresPerTask& y_per_task) {
  require_same_tasks(x_per_task, y_per_task);
  return improvement_unchecked(x_per_task, y_per_task);
}

Interval probability_of_improvement_interval(const ScoresPerTask& x_per_task, const ScoresPerTask& y_per_task, int reps,
                                             uint64_t seed, double confidence) {
  require_same_tasks(x_per_task, y_per_task);
  require_reps(reps);
  require_confidence(confidence);
  std::mt19937_64 rng(seed);
  ScoresPerTask x = x_per_task, y = y_per_task;
  std::vector<double> replicates(static_cast<size_t>(reps));
  for (size_t rep = 0; rep < replicates.size(); ++rep) {
    resample(x_per_task, rng, x);
    resample(y_per_task, rng, y);
    replicates[rep] = improvement_unchecked(x, y);
  }
  return percentile_interval(improvement_unchecked(x_per_task, y_per_task), std::move(replicates), confidence);
}

std::vector<double> performance_profile(const ScoresPerTask& scores_per_task, const std::vector<double>& taus) {
  require_tasks(scores_per_task, "the scores");
  for (size_t i = 0; i < taus.size(); ++i) {
    if (std::isnan(taus[i])) throw InputError(fmt::format("threshold {} of the performance profile is NaN", i));
  }
  std::vector<double> profile(taus.size(), 0.0);
  for (size_t i = 0; i < taus.size(); ++i) {
    double sum = 0.0;
    for (const auto& task : scores_per_task) {
      const auto above = std::count_if(task.begin(), task.end(), [&](double v) { return v > taus[i]; });
      sum += static_cast<double>(above) / static_cast<double>(task.size());
    }
    profile[i] = sum / static_cast<double>(scores_per_task.size());
  }
  return profile;
}

std::vector<double> linspace(double lo, double hi, int n) {
  if (n < 0) throw InputError(fmt::format("linspace needs a non-negative count, got {}", n));
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    throw InputError(fmt::format("linspace needs finite bounds, got {} and {}", lo, hi));
  }
  std::vector<double> v(static_cast<size_t>(n));
  if (n == 0) return v;
  v[0] = lo;
  if (n == 1) return v;
  const double step = (hi - lo) / static_cast<double>(n - 1);
  for (int i = 1; i < n - 1; ++i) v[static_cast<size_t>(i)] = lo + step * static_cast<double>(i);
  v.back() = hi;
  return v;
}

double normalized_score(double value, double random_score, double reference_score) {
  if (!std::isfinite(value) || !std::isfinite(random_score) || !std::isfinite(reference_score)) {
    throw InputError(
        fmt::format("normalized_score needs finite values, got value {}, random score {}, "
                    "reference score {}",
                    value, random_score, reference_score));
  }
  if (reference_score == random_score) {
    throw InputError(fmt::format("cannot normalize: the reference score equals the random score ({})", random_score));
  }
  return (value - random_score) / (reference_score - random_score);
}

SeedComparison compare_by_seed(const std::map<uint64_t, double>& mine, const std::map<uint64_t, double>& theirs) {
  std::vector<double> a, b, d;
  for (const auto& [seed, v] : mine) {
    const auto it = theirs.find(seed);
    if (it == theirs.end()) continue;
    a.push_back(v);
    b.push_back(it->second);
    d.push_back(v - it->second);
  }
  SeedComparison c;
  c.pairs = d.size();
  if (!d.empty()) {
    c.difference = summarize(d);
    c.p = paired_t_p_value(a, b);
    c.detectable = detectable_difference(c.difference.std, d.size());
  }
  return c;
}

}  // namespace cdm::experiments::report
