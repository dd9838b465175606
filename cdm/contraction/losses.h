#pragma once
// Contraction losses (paper Section 4.3, Eq. 15-17) and the temperature schedule.
//
//   difference: L = E[(1/β)·softplus(β·(E_{t+1} − α²E_t))]     (the paper's Eq. 16 as written)
//   raw:        L = E[(1/β)·softplus(β·(E_{t+1} − α²E_t)/Ē)]  (the paper's form with Ē = the batch's
//                                                            mean E_t: the hinge at the energies' scale)
//   ratio:      L = E[(1/β)·softplus(β·(E_{t+1}/E_t − α²))]   (scale-free, default)
//   L_metric = L_contract + λ_sym·E‖M − Mᵀ‖²_F + λ_eig·E[(λ_max/λ_min)²]

#include <string>

#include <torch/torch.h>

#include "cdm/contraction/energy.h"
#include "cdm/core/config.h"

namespace cdm::contraction {

// Fields are documented once, in visit() (`cdm config --markdown`).
struct ContractionLossConfig : config::Section {
  double alpha = 0.95;
  std::string form = "ratio";
  double beta_start = 1.0;
  double beta_end = 100.0;
  int beta_anneal_updates = 5000;
  double lambda_sym = 0.01;
  double lambda_eig = 0.001;
  bool regularize_metric = true;
  void visit(config::Visitor& v) override;
  void validate() const override;
};

// β after `update` metric updates: β_start·(β_end/β_start)^min(1, update/anneal).
double annealed_beta(const ContractionLossConfig& c, int64_t update);

// The hinge L_contract of energies (scalar tensor).
torch::Tensor contraction_loss(const torch::Tensor& e_now, const torch::Tensor& e_next, double alpha, double beta,
                               const std::string& form);
// E‖M − Mᵀ‖²_F over a batch of matrices [.., n, n].
torch::Tensor symmetry_penalty(const torch::Tensor& M);
// E[(λ_max/λ_min)²] over a batch of symmetric matrices [.., n, n] (differentiable).
torch::Tensor condition_penalty(const torch::Tensor& M);

// The terms of L_metric.
struct MetricLoss {
  torch::Tensor total;
  torch::Tensor contract;
  torch::Tensor symmetry;
  torch::Tensor condition;
};
MetricLoss metric_loss(const Energies& e, const ContractionLossConfig& c, double beta);

}  // namespace cdm::contraction
