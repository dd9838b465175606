#pragma once
// Training of a ProbabilisticEnsemble as mbrl-lib's ModelTrainer does it (the MBPO and PETS
// model): a random hold-out split, bootstrap resamples of the training rows per member, epochs of
// Adam minibatch steps on the NLL, the validation MSE of every member after each epoch, early
// stopping once `patience` epochs pass without any member improving its best score by at least
// `improvement` (relative), the weights of the last improving epoch restored, and the E members of
// lowest validation MSE under those weights made the elites. Without a hold-out (ratio 0) the
// training rows validate.

#include <cstdint>

#include <torch/torch.h>

#include "cdm/core/config.h"
#include "cdm/core/random.h"
#include "cdm/data/batch.h"
#include "cdm/models/probabilistic_ensemble.h"
#include "cdm/nn/adam.h"

namespace cdm::models {

// Defaults: mbrl-lib's MBPO model training (mbrl/examples/conf/overrides/mbpo_halfcheetah.yaml:
// model_lr 0.001, model_wd 0.00001, model_batch_size 256, validation_ratio 0.2, patience 5;
// mbrl/models/model_trainer.py: improvement_threshold 0.01).
// Fields are documented once, in visit() (`cdm config --markdown`).
struct ModelTrainingConfig : config::Section {
  double lr = 1e-3;
  double weight_decay = 1e-5;
  int batch_size = 256;
  double holdout_ratio = 0.2;
  int64_t max_holdout = 5000;
  int patience = 5;
  double improvement = 0.01;
  int max_epochs = 0;
  bool bootstrap = true;
  void visit(config::Visitor& v) override;
};

// What one fit did.
struct FitResult {
  int epochs = 0;                  // epochs run
  double train_loss = 0.0;         // mean loss of the last epoch's minibatches
  torch::Tensor val_mse;           // [K] validation MSE of each member with the weights kept
  torch::Tensor holdout;           // int64 row indices (into the fitted batch) of the validation rows
  torch::Tensor elites;            // int64 [E]
  // Mean validation MSE of the elites.
  double elite_val_mse() const { return val_mse.index_select(0, elites).mean().item<double>(); }
};

class ProbabilisticTrainer {
 public:
  ProbabilisticTrainer(ProbabilisticEnsemble model, const ModelTrainingConfig& config);

  // Fits the input normaliser and the members to the transitions `data` ([N]-batch: obs, act,
  // reward, next_obs; at least two rows), drawing the split, the bootstrap and the minibatch order
  // from `rng`. Leaves the model with its best weights and elites.
  FitResult fit(const data::Batch& data, Rng& rng);

  nn::Adam& optimizer() { return optimizer_; }
  const ModelTrainingConfig& config() const { return config_; }

 private:
  ProbabilisticEnsemble model_;
  ModelTrainingConfig config_;
  nn::Adam optimizer_;
};

// A uniformly random permutation of 0..n−1 (int64 [n]) drawn from `rng`.
torch::Tensor random_permutation(int64_t n, Rng& rng);

}  // namespace cdm::models
