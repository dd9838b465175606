#pragma once
// The trust-region pieces of CPO (Achiam et al. 2017): the conjugate-gradient solver and the
// analytic solution of the step problem
//
//   max_x gᵀx   subject to   ½ xᵀHx ≤ δ,   c + bᵀx ≤ 0,
//
// with g the reward surrogate's gradient, b the cost surrogate's (scaled to episode costs), c the
// current episode cost minus the budget and H the Fisher matrix. With q = gᵀH⁻¹g, r = gᵀH⁻¹b and
// s = bᵀH⁻¹b the solution is x = α·H⁻¹g − β·H⁻¹b.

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

}  // namespace cdm::baselines
