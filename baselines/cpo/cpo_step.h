#pragma once
// The trust-region pieces of CPO (Achiam et al. 2017): the conjugate-gradient solver and the
// analytic solution of the step problem
//
//   max_x gᵀx   subject to   ½ xᵀHx ≤ δ,   c + bᵀx ≤ 0,
//
// with g the reward surrogate's gradient, b the cost surrogate's (scaled to episode costs), c the
// current episode cost minus the budget and H the Fisher matrix. With q = gᵀH⁻¹g, r = gᵀH⁻¹b and
// s = bᵀH⁻¹b the solution is x = α·H⁻¹g − β·H⁻¹b.

#include <cmath>
#include <cstdint>
#include <functional>

#include <torch/torch.h>

namespace cdm::baselines {

// Solves A x = b for a symmetric positive definite A given by its product v ↦ A v: at most
// `iterations` CG steps, stopping early once ‖residual‖² < residual_tol. b is a vector [d].
torch::Tensor conjugate_gradient(const std::function<torch::Tensor(const torch::Tensor&)>& product,
                                 const torch::Tensor& b, int iterations, double residual_tol = 1e-10);

enum class CpoCase {
  unconstrained,  // the trust-region step along H⁻¹g already satisfies the cost constraint (or b ≈ 0)
  constrained,    // both constraints active: the dual solution
  recovery,       // no point of the trust region is feasible: the step that most decreases the cost
};

struct CpoDirection {
  double alpha = 0.0;  // coefficient of H⁻¹g
  double beta = 0.0;   // coefficient of −H⁻¹b
  CpoCase kind = CpoCase::unconstrained;
};

// The analytic solution for q, r, s (as above; q, s ≥ 0), c and δ > 0.
//   unconstrained: α = √(2δ/q), β = 0, when c + √(2δ/q)·r ≤ 0 or s ≈ 0;
//   recovery:      α = 0, β = √(2δ/s), when c > √(2δ·s);
//   constrained:   λ = √((q − r²/s) / (2δ − c²/s)), α = 1/λ, β = r/(λs) + c/s (the Lagrange multiplier
//                  of the cost constraint is ν = (r + λc)/s and x = (H⁻¹g − ν·H⁻¹b)/λ).
CpoDirection cpo_direction(double q, double r, double s, double c, double delta);

// The constraint's value J_C (the expected summed cost of an episode) and the mean episode length
// H that scales the cost surrogate's gradient b into episode units (x ↦ c + bᵀx is then the change
// of J_C; jachiam/cpo sampler_safe.py: `safety_rescale` = rollout rows / episodes).
struct EpisodeCostEstimate {
  double cost = std::nan("");
  double length = std::nan("");
  bool known() const { return std::isfinite(cost) && std::isfinite(length) && length > 0; }
};

// This iteration's estimate. `finished` episodes ended during the rollout with mean summed cost
// `mean_cost` and mean length `mean_length`: their means are the estimate (OmniSafe's
// `Metrics/EpCost`; jachiam/cpo's `safety_eval` over the batch's paths). When none finished, the
// last known estimate `last` stands (OmniSafe keeps the last logged EpCost). Before any episode
// has finished, the rollout's mean cost per step times the task's time limit (the length of a
// whole episode; without a limit, the rollout's steps per environment) with that length.
EpisodeCostEstimate estimate_episode_cost(int finished, double mean_cost, double mean_length,
                                          const EpisodeCostEstimate& last, double cost_per_step, int time_limit,
                                          int64_t steps_per_env);

// The line search's test of a candidate step (jachiam/cpo conjugate_constraint_optimizer.py;
// OmniSafe cpo.py `_cpo_search_step`): the mean KL within `max_kl` (and finite), the cost
// surrogate's change within max(−c, 0) (c = J_C − budget), and a reward surrogate that does not
// decrease only when the current policy is feasible (c < 0). An infeasible policy's step is judged
// by its cost alone (jachiam's recovery `line_search(False, True, True)`; OmniSafe checks the
// reward only for optim_case > 1), so a step back under the budget that costs reward is taken.
bool cpo_accepts_step(double kl, double max_kl, double reward_gain, double cost_change, double violation);

}  // namespace cdm::baselines
