#include "cdm/contraction/certificate.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "cdm/core/error.h"

namespace cdm::contraction {
namespace {

DisplacementConfig exact_closed_loop() {
  DisplacementConfig c;
  c.method = "jvp";
  c.loop = "closed";
  return c;
}

// ξᵀ M ξ for [B, n, n] and [B, n] (double).
torch::Tensor energy_of(const torch::Tensor& M, const torch::Tensor& xi) {
  return (torch::matmul(M, xi.unsqueeze(-1)).squeeze(-1) * xi).sum(-1);
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

Proportion wilson_interval(int64_t successes, int64_t trials, double z) {
  if (trials < 0 || successes < 0 || successes > trials) {
    throw Error(fmt::format("wilson_interval: {} successes of {} trials", successes, trials));
  }
  Proportion p;
  p.successes = successes;
  p.trials = trials;
  if (trials == 0) {
    p.value = std::nan("");
    p.low = 0.0;
    p.high = 1.0;
    return p;
  }
  const double n = static_cast<double>(trials), ph = static_cast<double>(successes) / n, z2 = z * z;
  const double centre = (ph + z2 / (2 * n)) / (1 + z2 / n);
  const double half = z / (1 + z2 / n) * std::sqrt(ph * (1 - ph) / n + z2 / (4 * n * n));
  p.value = ph;
  // The bounds are exact at the extremes (no rounding around 0 or 1).
  p.low = successes == 0 ? 0.0 : std::max(0.0, centre - half);
  p.high = successes == trials ? 1.0 : std::min(1.0, centre + half);
  return p;
}

torch::Tensor metric_at(const MetricFunction& metric, const torch::Tensor& x) {
  torch::NoGradGuard no_grad;
  if (!metric) {
    const auto n = x.size(-1);
    return torch::eye(n, x.options().dtype(torch::kDouble)).expand({x.size(0), n, n});
  }
  return metric(x).to(torch::kDouble);
}

Linearization closed_loop_jacobian(const Dynamics& f, const Controller& pi, const Tangents& tangents,
                                   const torch::Tensor& x) {
  const auto n = x.size(-1);
  const auto c = exact_closed_loop();
  std::vector<torch::Tensor> columns;
  Linearization out;
  for (int64_t i = 0; i < n; ++i) {
    auto e = torch::zeros_like(x);
    e.select(-1, i).fill_(1.0);
    const auto d = propagate(f, pi, x, {}, e, c, /*differentiable=*/false, tangents);
    if (d.delta_next.size(0) != 1) {
      throw Error(fmt::format("closed_loop_jacobian: the model must be one combined member, got {}",
                              d.delta_next.size(0)));
    }
    columns.push_back(d.delta_next[0].to(torch::kDouble));
    if (i == 0) out.next = d.next_state[0];
  }
  out.jacobian = torch::stack(columns, -1);  // [B, n, n], column i = J e_i
  return out;
}

torch::Tensor worst_case_gain(const torch::Tensor& J, const torch::Tensor& M_now, const torch::Tensor& M_next) {
  const auto B = J.size(0), n = J.size(-1);
  const auto j = J.to(torch::kDouble).contiguous().cpu();
  const auto a = M_now.to(torch::kDouble).contiguous().cpu();
  const auto b = M_next.to(torch::kDouble).contiguous().cpu();
  auto out = torch::empty({B}, torch::kDouble);
  using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> solver;
  for (int64_t k = 0; k < B; ++k) {
    const Eigen::Map<const Mat> Jk(j.data_ptr<double>() + k * n * n, n, n);
    const Eigen::Map<const Mat> Mk(a.data_ptr<double>() + k * n * n, n, n);
    const Eigen::Map<const Mat> Nk(b.data_ptr<double>() + k * n * n, n, n);
    const Eigen::MatrixXd lhs = Jk.transpose() * Nk * Jk;
    const Eigen::MatrixXd rhs = Mk;
    solver.compute(0.5 * (lhs + lhs.transpose()), 0.5 * (rhs + rhs.transpose()), Eigen::EigenvaluesOnly);
    if (solver.info() != Eigen::Success) {
      throw Error(fmt::format("worst_case_gain: the metric at state {} is not positive definite", k));
    }
    out[k] = solver.eigenvalues().maxCoeff();
  }
  return out;
}

OneStepCertificate one_step_certificate(const MetricFunction& metric, const Dynamics& f, const Controller& pi,
                                        const Tangents& tangents, const torch::Tensor& states,
                                        const OneStepOptions& o) {
  if (states.dim() != 2 || states.size(0) == 0) throw Error("one_step_certificate: states must be [N > 0, n]");
  if (o.directions < 1) throw Error("one_step_certificate: at least one direction per state");
  torch::NoGradGuard no_grad;
  const double a2 = o.alpha * o.alpha;
  int64_t random_ok = 0, sampled_ok = 0, exact_ok = 0;
  double ratio_sum = 0.0;
  std::vector<double> gains;
  double lmin = std::numeric_limits<double>::infinity(), lmax = -lmin;
  const int64_t N = states.size(0), n = states.size(1);
  for (int64_t start = 0; start < N; start += o.chunk) {
    const auto x = states.slice(0, start, std::min(N, start + o.chunk));
    const int64_t B = x.size(0);
    const auto lin = closed_loop_jacobian(f, pi, tangents, x);
    const auto M_now = metric_at(metric, x), M_next = metric_at(metric, lin.next);
    const auto eig_now = torch::linalg_eigvalsh(M_now), eig_next = torch::linalg_eigvalsh(M_next);
    lmin = std::min({lmin, eig_now.min().item<double>(), eig_next.min().item<double>()});
    lmax = std::max({lmax, eig_now.max().item<double>(), eig_next.max().item<double>()});
    // Random directions: ξ [B, D, n], δ = Jξ.
    const auto xi = torch::randn({B, o.directions, n}, torch::kDouble);
    const auto delta = torch::matmul(xi, lin.jacobian.transpose(-1, -2));
    const auto e_now = (torch::matmul(xi, M_now) * xi).sum(-1);
    const auto e_next = (torch::matmul(delta, M_next) * delta).sum(-1);
    const auto holds = e_next.le(a2 * e_now);  // [B, D]
    random_ok += holds.select(1, 0).sum().item<int64_t>();
    sampled_ok += holds.all(1).sum().item<int64_t>();
    ratio_sum += (e_next.select(1, 0) / e_now.select(1, 0)).sum().item<double>();
    const auto gain = worst_case_gain(lin.jacobian, M_now, M_next);
    exact_ok += gain.le(a2).sum().item<int64_t>();
    const auto* g = gain.data_ptr<double>();
    gains.insert(gains.end(), g, g + B);
  }
  OneStepCertificate c;
  c.random_direction = wilson_interval(random_ok, N);
  c.sampled_worst = wilson_interval(sampled_ok, N);
  c.exact_worst = wilson_interval(exact_ok, N);
  c.mean_ratio = ratio_sum / static_cast<double>(N);
  c.median_worst_gain = median(gains);
  c.lambda_min = lmin;
  c.lambda_max = lmax;
  return c;
}

std::vector<double> model_energy_decay(const MetricFunction& metric, const Dynamics& f, const Controller& pi,
                                       const Tangents& tangents, const torch::Tensor& states, int horizon) {
  if (horizon < 0) throw Error("model_energy_decay: horizon must be >= 0");
  torch::NoGradGuard no_grad;
  const auto c = exact_closed_loop();
  auto x = states;
  auto xi = torch::randn_like(states);
  const auto e0 = energy_of(metric_at(metric, x), xi.to(torch::kDouble));
  auto alive = torch::isfinite(e0) & e0.gt(0);
  std::vector<double> decay{1.0};
  for (int t = 1; t <= horizon; ++t) {
    const auto d = propagate(f, pi, x, {}, xi, c, /*differentiable=*/false, tangents);
    x = d.next_state[0];
    xi = d.delta_next[0];
    const auto e = energy_of(metric_at(metric, x), xi.to(torch::kDouble));
    const auto ratio = e / e0;
    alive = alive & torch::isfinite(ratio) & torch::isfinite(x).all(-1);
    const auto kept = alive.sum().item<int64_t>();
    decay.push_back(kept > 0 ? torch::where(alive, ratio, torch::zeros_like(ratio)).sum().item<double>() /
                                   static_cast<double>(kept)
                             : std::nan(""));
    x = torch::where(alive.unsqueeze(-1), x, torch::zeros_like(x));
    xi = torch::where(alive.unsqueeze(-1), xi, torch::zeros_like(xi));
  }
  return decay;
}

ExponentialFit fit_exponential_bound(const std::vector<std::vector<double>>& ratios) {
  // Mean log-ratio per step over the pairs present there.
  std::vector<double> ts, logs;
  int64_t points = 0;
  for (size_t t = 0; t < ratios.size(); ++t) {
    double sum = 0.0;
    int64_t count = 0;
    for (double r : ratios[t]) {
      if (r > 0 && std::isfinite(r)) {
        sum += std::log(r);
        ++count;
      }
    }
    points += count;
    if (count > 0) {
      ts.push_back(static_cast<double>(t));
      logs.push_back(sum / static_cast<double>(count));
    }
  }
  ExponentialFit fit;
  fit.points = points;
  if (ts.size() < 2) throw Error("fit_exponential_bound: ratios at two or more steps are needed");
  double mt = 0, ml = 0;
  for (size_t i = 0; i < ts.size(); ++i) {
    mt += ts[i];
    ml += logs[i];
  }
  mt /= static_cast<double>(ts.size());
  ml /= static_cast<double>(ts.size());
  double sxy = 0, sxx = 0;
  for (size_t i = 0; i < ts.size(); ++i) {
    sxy += (ts[i] - mt) * (logs[i] - ml);
    sxx += (ts[i] - mt) * (ts[i] - mt);
  }
  fit.lambda = -sxy / sxx;
  double C = 0.0;
  for (size_t t = 0; t < ratios.size(); ++t) {
    for (double r : ratios[t]) {
      if (std::isfinite(r)) C = std::max(C, r * std::exp(fit.lambda * static_cast<double>(t)));
    }
  }
  fit.C = C;
  return fit;
}

}  // namespace cdm::contraction
