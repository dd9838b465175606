#include "cdm/models/ensemble_trainer.h"

namespace cdm::models {

void OptimizerConfig::visit(config::Visitor& v) {
  v.field("lr", lr, "Adam learning rate", config::open_closed(0, 1));
  v.field("weight_decay", weight_decay, "L2 weight decay of Adam", config::closed(0, 1));
  v.field("grad_clip", grad_clip, "gradient-norm clip; 0 = off", config::at_least(0));
}

EnsembleTrainer::EnsembleTrainer(DynamicsEnsemble model, const OptimizerConfig& config)
    : model_(std::move(model)),
      config_(config),
      optimizer_(model_->parameters(), torch::optim::AdamOptions(config.lr).weight_decay(config.weight_decay)) {}

double EnsembleTrainer::step(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& next_obs) {
  model_->train();
  auto [loss, mse] = model_->loss(obs, act, next_obs);
  optimizer_.zero_grad();
  loss.backward();
  clip_grad_norm(model_->parameters(), config_.grad_clip);
  optimizer_.step();
  return mse.item<double>();
}

double clip_grad_norm(const std::vector<torch::Tensor>& params, double max_norm) {
  if (max_norm <= 0) return 0.0;
  return torch::nn::utils::clip_grad_norm_(params, max_norm);
}

}  // namespace cdm::models
