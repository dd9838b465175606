#include "baselines/cpo/cpo_step.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "cdm/core/error.h"

namespace cdm::baselines {

torch::Tensor conjugate_gradient(const std::function<torch::Tensor(const torch::Tensor&)>& product,
                                 const torch::Tensor& b, int iterations, double residual_tol) {
  auto x = torch::zeros_like(b);
  auto r = b.clone(), p = b.clone();
  double rr = r.dot(r).item<double>();
  for (int i = 0; i < iterations && rr >= residual_tol; ++i) {
    const auto Ap = product(p);
    const double pAp = p.dot(Ap).item<double>();
    if (!(pAp > 0)) break;  // not positive definite along p (or p = 0): stop with the current x
    const double a = rr / pAp;
    x.add_(p, a);
    r.add_(Ap, -a);
    const double rr_new = r.dot(r).item<double>();
    p = r + p * (rr_new / rr);
    rr = rr_new;
  }
  return x;
}

CpoDirection cpo_direction(double q, double r, double s, double c, double delta) {
  if (!(delta > 0) || !(q >= 0) || !(s >= 0) || !std::isfinite(r) || !std::isfinite(c)) {
    throw Error(fmt::format("cpo_direction: needs δ > 0, q ≥ 0, s ≥ 0 and finite r, c; got δ {}, q {}, r {}, s {}, c {}",
                            delta, q, r, s, c));
  }
  constexpr double kTiny = 1e-12;
  CpoDirection d;
  const double unconstrained_alpha = q > kTiny ? std::sqrt(2.0 * delta / q) : 0.0;
  if (s <= kTiny || c + unconstrained_alpha * r <= 0.0) {
    d.alpha = unconstrained_alpha;
    d.kind = CpoCase::unconstrained;
    return d;
  }
  if (c > std::sqrt(2.0 * delta * s)) {
    d.beta = std::sqrt(2.0 * delta / s);
    d.kind = CpoCase::recovery;
    return d;
  }
  const double A = std::max(q - r * r / s, 0.0), B = 2.0 * delta - c * c / s;
  d.kind = CpoCase::constrained;
  if (A <= kTiny || B <= kTiny) {
    // g ∥ b, or the constraint's plane touches the trust region at one point: the projection.
    d.alpha = 0.0;
    d.beta = c / s;
    return d;
  }
  const double lambda = std::sqrt(A / B);
  d.alpha = 1.0 / lambda;
  d.beta = r / (lambda * s) + c / s;
  return d;
}

EpisodeCostEstimate estimate_episode_cost(int finished, double mean_cost, double mean_length,
                                          const EpisodeCostEstimate& last, double cost_per_step, int time_limit,
                                          int64_t steps_per_env) {
  const EpisodeCostEstimate measured{mean_cost, mean_length};
  if (finished > 0 && measured.known()) return measured;
  if (last.known()) return last;
  const double length = time_limit > 0 ? static_cast<double>(time_limit) : static_cast<double>(steps_per_env);
  if (!(length > 0) || !std::isfinite(cost_per_step)) {
    throw Error(fmt::format("CPO: no episode cost to estimate (cost per step {}, episode length {})", cost_per_step,
                            length));
  }
  return {cost_per_step * length, length};
}

bool cpo_accepts_step(double kl, double max_kl, double reward_gain, double cost_change, double violation) {
  if (!std::isfinite(kl) || kl > max_kl || !std::isfinite(reward_gain)) return false;
  if (!std::isfinite(cost_change) || cost_change > std::max(-violation, 0.0)) return false;
  const bool feasible = violation < 0.0;
  return !feasible || reward_gain >= 0.0;
}

}  // namespace cdm::baselines
