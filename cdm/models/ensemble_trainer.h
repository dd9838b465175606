#pragma once
// Gradient steps of a DynamicsEnsemble on per-member (bootstrap) minibatches.

#include <torch/torch.h>

#include "cdm/core/config.h"
#include "cdm/models/dynamics_ensemble.h"
#include "cdm/nn/adam.h"

namespace cdm::models {

// Optimiser settings of the model (Appendix C.2: Adam, lr 1e-3, gradient-norm clip 1.0).
// Fields are documented once, in visit() (`cdm config --markdown`).
struct OptimizerConfig : config::Section {
  double lr = 1e-3;
  double weight_decay = 0.0;
  double grad_clip = 1.0;
  void visit(config::Visitor& v) override;
};

class EnsembleTrainer {
 public:
  EnsembleTrainer(DynamicsEnsemble model, const OptimizerConfig& config);
  // One Adam step on batches [K, B, ·] (member k trains on row k); returns the mean member MSE.
  double step(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& next_obs);
  nn::Adam& optimizer() { return optimizer_; }

 private:
  DynamicsEnsemble model_;
  OptimizerConfig config_;
  nn::Adam optimizer_;
};

// nn::Adam's options for an OptimizerConfig.
nn::AdamOptions adam_options(const OptimizerConfig& config);

}  // namespace cdm::models
