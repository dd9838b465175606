#pragma once
// Certificates of a closed loop x_{t+1} = f(x_t, π(x_t)) under a metric M(x): the measurable forms
// of the paper's Theorem 1 (one-step and multi-step contraction), Theorem 2 (model-error
// resilience) and Corollary 1 (basin of attraction), with the sample counts and intervals they
// rest on. The model-based parts are here; those that drive the true environment are in
// experiments/certify.h.
//
// Everything is linearised exactly: the closed-loop Jacobian J = ∂f/∂x + ∂f/∂u·∂π/∂x comes from
// one JVP per basis direction (propagate() with the exact method), and the worst direction of a
// state is the largest eigenvalue of the generalised problem JᵀM(x')J v = λ M(x) v (Eigen, double
// precision): E_{t+1}/E_t ≤ λ_max for every displacement, with equality along its eigenvector.

#include <cstdint>
#include <functional>
#include <vector>

#include <torch/torch.h>

#include "cdm/contraction/displacement.h"

namespace cdm::contraction {

// M(x) [B, n, n] of states [B, n]; an empty function is the Euclidean metric M = I.
using MetricFunction = std::function<torch::Tensor(const torch::Tensor&)>;

// A proportion with its Wilson score interval (95 % for the default z).
struct Proportion {
  int64_t successes = 0;
  int64_t trials = 0;
  double value = 0.0;  // successes / trials
  double low = 0.0;
  double high = 0.0;
};
Proportion wilson_interval(int64_t successes, int64_t trials, double z = 1.959963984540054);

// The metric at states [B, n] in double precision (the identity for an empty function).
torch::Tensor metric_at(const MetricFunction& metric, const torch::Tensor& x);

// The closed loop linearised at states x [B, n]: next states f(x, π(x)) [B, n] and the Jacobians
// [B, n, n] (double precision), from the combined model's single member ([1, B, n] predictions).
struct Linearization {
  torch::Tensor next;
  torch::Tensor jacobian;
};
Linearization closed_loop_jacobian(const Dynamics& f, const Controller& pi, const Tangents& tangents,
                                   const torch::Tensor& x);

// Per state, the largest λ of JᵀM_next J v = λ M_now v, [B] double: the largest E_{t+1}/E_t over all
// displacement directions. M_now must be positive definite.
torch::Tensor worst_case_gain(const torch::Tensor& J, const torch::Tensor& M_now, const torch::Tensor& M_next);

// The one-step condition E_{t+1} ≤ α²E_t at a set of states.
struct OneStepOptions {
  double alpha = 0.95;
  int directions = 32;   // random displacements per state for the sampled worst case
  int64_t chunk = 2048;  // states per batch
};
struct OneStepCertificate {
  Proportion random_direction;  // holds for one random displacement per state
  Proportion sampled_worst;     // holds for every one of `directions` random displacements
  Proportion exact_worst;       // holds for every direction (worst-case gain ≤ α²)
  double mean_ratio = 0.0;      // mean E_{t+1}/E_t of the random displacements
  double median_worst_gain = 0.0;  // median over states of the worst-case gain
  double lambda_min = 0.0;      // smallest eigenvalue of M over the states and their successors (m)
  double lambda_max = 0.0;      // largest (M̄)
};
OneStepCertificate one_step_certificate(const MetricFunction& metric, const Dynamics& f, const Controller& pi,
                                        const Tangents& tangents, const torch::Tensor& states,
                                        const OneStepOptions& options);

// Mean E_t/E_0 for t = 0..horizon along model trajectories from `states` (one random displacement
// each, propagated by the closed-loop Jacobian: the linearised decay Theorem 1 speaks of).
// Trajectories whose state or energy stops being finite are dropped from that step on.
std::vector<double> model_energy_decay(const MetricFunction& metric, const Dynamics& f, const Controller& pi,
                                       const Tangents& tangents, const torch::Tensor& states, int horizon);

// The bound ‖δx_t‖ ≤ C·e^{−λt}·‖δx_0‖ fitted to ratios r[t][i] = ‖δx_t‖/‖δx_0‖ of trajectory pairs
// i (rows may be shorter than others where a pair ended): λ is minus the least-squares slope of the
// mean log-ratio over t, C the smallest constant for which the bound holds at every point.
struct ExponentialFit {
  double C = 0.0;
  double lambda = 0.0;
  int64_t points = 0;
};
ExponentialFit fit_exponential_bound(const std::vector<std::vector<double>>& ratios);

}  // namespace cdm::contraction
