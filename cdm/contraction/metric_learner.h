#pragma once
// Gradient steps of the contraction metric on virtual displacements through the learned model.

#include <cstdint>

#include <torch/torch.h>

#include "cdm/contraction/displacement.h"
#include "cdm/contraction/energy.h"
#include "cdm/contraction/losses.h"
#include "cdm/models/contraction_metric.h"
#include "cdm/models/ensemble_trainer.h"
#include "cdm/nn/adam.h"

namespace cdm::contraction {

// Outcome of one metric update.
struct MetricUpdateStats {
  double loss = 0.0;        // L_metric
  double contract = 0.0;    // L_contract
  double symmetry = 0.0;    // ‖M − Mᵀ‖²_F (zero for LLᵀ + εI up to rounding)
  double condition = 0.0;   // E[(λ_max/λ_min)²]
  double beta = 0.0;        // softplus temperature used
  ContractionDiagnostics diagnostics;
};

class MetricLearner {
 public:
  MetricLearner(models::ContractionMetric metric, const models::OptimizerConfig& optimizer,
                const ContractionLossConfig& loss, const DisplacementConfig& displacement);
  // One Adam step of L_metric on states x [B, n] with actions act [B, m] (used by the open loop).
  // `tangents` as for propagate().
  MetricUpdateStats update(const Dynamics& f, const Controller& controller, const torch::Tensor& x,
                           const torch::Tensor& act, const Tangents& tangents = {});
  int64_t updates() const { return updates_; }
  void set_updates(int64_t n) { updates_ = n; }
  nn::Adam& optimizer() { return optimizer_; }

 private:
  models::ContractionMetric metric_;
  models::OptimizerConfig opt_config_;
  ContractionLossConfig loss_;
  DisplacementConfig disp_;
  nn::Adam optimizer_;
  int64_t updates_ = 0;
};

}  // namespace cdm::contraction
