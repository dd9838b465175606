#include "cdm/models/ensemble_trainer.h"

#include "cdm/nn/gradients.h"

namespace cdm::models {

void OptimizerConfig::visit(config::Visitor& v) {
  v.field("lr", lr, "Adam learning rate", config::open_closed(0, 1));
  v.field("weight_decay", weight_decay, "L2 weight decay of Adam", config::closed(0, 1));
  v.field("grad_clip", grad_clip, "gradient-norm clip; 0 = off", config::at_least(0));
}

nn::AdamOptions adam_options(const OptimizerConfig& config) {
  nn::AdamOptions o;
  o.lr = config.lr;
  o.weight_decay = config.weight_decay;
  return o;
}

EnsembleTrainer::EnsembleTrainer(DynamicsEnsemble model, const OptimizerConfig& config)
    : model_(std::move(model)), config_(config), optimizer_(model_->parameters(), adam_options(config)) {}

double EnsembleTrainer::step(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& next_obs) {
  model_->train();
  auto [loss, mse] = model_->loss(obs, act, next_obs);
  optimizer_.zero_grad();
  loss.backward();
  nn::clip_grad_norm(optimizer_.parameters(), config_.grad_clip);
  optimizer_.step();
  return mse.item<double>();
}

}  // namespace cdm::models
