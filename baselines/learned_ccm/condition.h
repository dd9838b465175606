#pragma once
// C3M's contraction condition (Sun, Jha, Fan 2020) in discrete time, on a learned model closed by
// a policy.
//
// For x' = f(x, π(x)) with the exact closed-loop Jacobian A_cl = ∂f/∂x + ∂f/∂u·∂π/∂x, contraction
// at rate α in the metric M = W⁻¹, A_clᵀ M(x') A_cl ⪯ α² M(x), is equivalent to
//   C(x) = A_cl W(x) A_clᵀ − α² W(x') ⪯ 0
// (with B = W(x')^{-1/2} A_cl W(x)^{1/2}: BᵀB ⪯ α²I ⇔ BBᵀ ⪯ α²I). C3M writes its condition
// Ṁ + A_clᵀM + MA_cl + 2λM ≺ 0 for M = W⁻¹ (sundw2014/C3M main.py: `M = torch.inverse(W)`, then
// `Contraction = dot_M + (A + BK)ᵀM + M(A + BK) + 2λM`), and only its control-direction conditions
// C1, C2 for W; the discrete form here is equivalent to the one for M and needs no inverse.
// C3M's losses, with unit directions z drawn per state:
//   condition: E[relu(zᵀ(C + ε·I)z)]      bound: E[relu(zᵀ(W(x) − w_ub·I)z)]
// C3M averages its hinge over the violating (z, x) pairs only; the mean here is over all pairs, so
// the policy's term fades as the condition comes to hold instead of keeping its full strength.

#include <string>

#include <torch/torch.h>

#include "baselines/learned_ccm/dual_metric.h"
#include "cdm/contraction/displacement.h"
#include "cdm/core/config.h"

namespace cdm::baselines {

// The condition and its weights (config section `ccm`). Fields are documented once, in visit().
struct CcmConfig : config::Section {
  double alpha = 0.95;
  double margin = 0.01;
  int directions = 8;
  double beta = 0.1;
  std::string jacobian = "combined";
  void visit(config::Visitor& v) override;
};

// A learned model closed by a policy, linearised at a state batch x [B, n].
struct ClosedLoopLinearization {
  torch::Tensor next_state;  // [K, B, n], f(x, π(x)) per member (K = 1 for the combined model)
  torch::Tensor jacobian;    // [K, B, n, n], A_cl[k, b, j, i] = ∂x'_j/∂x_i
};

// A_cl by n forward-mode passes with the basis tangents e_1 … e_n (exact, no finite difference),
// all in one batch of n·B rows; differentiable in whatever f and π are.
ClosedLoopLinearization closed_loop_jacobian(const contraction::DynamicsTangent& f,
                                             const contraction::ControllerTangent& policy, const torch::Tensor& x);

// C = A W Aᵀ − α² W' for A [.., n, n], W [.., n, n] and W' [.., n, n] (broadcast).
torch::Tensor condition_matrix(const torch::Tensor& A, const torch::Tensor& W_now, const torch::Tensor& W_next,
                               double alpha);

// Unit directions [B, D, n] drawn from LibTorch's generator.
torch::Tensor random_directions(int64_t batch, int64_t count, int64_t n, const torch::TensorOptions& options);

// E[relu(zᵀ(S + shift·I)z)] over matrices S [K, B, n, n] and directions z [B, D, n] (scalar tensor).
torch::Tensor positive_part_hinge(const torch::Tensor& S, const torch::Tensor& z, double shift);

// Everything C3M measures at one state batch.
struct CcmTerms {
  torch::Tensor condition;           // [K, B, n, n], C(x)
  torch::Tensor condition_loss;      // E[relu(zᵀ(C + εI)z)]
  torch::Tensor bound_loss;          // E[relu(zᵀ(W(x) − w_ub I)z)]
  torch::Tensor violation_fraction;  // share of (member, state) pairs with λ_max(C) ≥ 0 (detached)
};

// The terms at states x [B, n] for the linearisation `lin` at x, with the metric W. Gradients flow
// into W's parameters and through `lin` (whatever requires grad there).
CcmTerms ccm_terms(DualMetric& metric, const ClosedLoopLinearization& lin, const torch::Tensor& x,
                   const CcmConfig& config);

}  // namespace cdm::baselines
