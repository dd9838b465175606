#pragma once
// The networks of CDM's contraction terms at the paper's sizes (ensemble K = 5, 3 × 256 in evaluation
// mode; policy 2 × 256; metric 2 × 128), wired as the CDM agent wires them (forward-mode passes,
// the combined model's energy), with a batch of states and actions on bench::device(). Shared by the
// update benchmarks and the GEMM floors.

#include <cstdint>

#include <torch/torch.h>

#include "cdm/contraction/displacement.h"
#include "cdm/models/contraction_metric.h"
#include "cdm/models/dynamics_ensemble.h"
#include "cdm/models/gaussian_policy.h"

namespace cdm::bench {

// The metric update's batch (the stability term takes its first 64 rows).
constexpr int64_t kContractionBatch = 256;
constexpr int64_t kStabilityBatch = 64;

struct ContractionSetup {
  models::DynamicsEnsemble model{nullptr};
  models::GaussianPolicy policy{nullptr};
  models::ContractionMetric metric{nullptr};
  contraction::Dynamics f;
  contraction::Controller pi;
  contraction::Tangents tangents;  // the forward-mode passes, as the agent uses them
  torch::Tensor x, u;              // [kContractionBatch, n], [kContractionBatch, m]

  ContractionSetup(int64_t n, int64_t m);
  ContractionSetup(const ContractionSetup&) = delete;  // the closures hold `this`
  ContractionSetup& operator=(const ContractionSetup&) = delete;
};

// The action width of the environment with state width n (Pendulum 3, CartPole 4: 1; HalfCheetah 17: 6).
int64_t action_dim_for(int64_t n);

}  // namespace cdm::bench
