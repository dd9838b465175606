#pragma once
// Contraction energies E_t = ξᵀM(x_t)ξ and E_{t+1} = δx'ᵀM(x_{t+1})δx', and their diagnostics.

#include <string>

#include <torch/torch.h>

#include "cdm/contraction/displacement.h"
#include "cdm/models/contraction_metric.h"

namespace cdm::contraction {

// Energies of a batch of displacements.
struct Energies {
  torch::Tensor now;          // [B], E_t
  torch::Tensor next;         // [B], E_{t+1} combined over members (mean or max)
  torch::Tensor metric_now;   // [B, n, n], M(x_t) (undefined unless asked for)
};

// Evaluates the metric at x and at the members' next states (one pass, ContractionMetricImpl::energies)
// and forms the energies; with_metric adds M(x_t) for the metric's penalties. `reduce`: "mean" or
// "max" over the members, "weighted" for a single (combined) member, see combined_dynamics().
Energies energies(models::ContractionMetric& metric, const torch::Tensor& x, const Displacements& d,
                  const std::string& reduce, bool with_metric = true);

// Diagnostics of a batch: the fraction of states with E_{t+1} ≤ α²E_t and the mean E_{t+1}/E_t.
struct ContractionDiagnostics {
  double contraction_rate = 0.0;
  double energy_ratio = 0.0;
};
ContractionDiagnostics diagnose(const Energies& e, double alpha);

}  // namespace cdm::contraction
