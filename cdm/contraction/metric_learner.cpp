#include "cdm/contraction/metric_learner.h"

#include "cdm/nn/gradients.h"

namespace cdm::contraction {

MetricLearner::MetricLearner(models::ContractionMetric metric, const models::OptimizerConfig& optimizer,
                             const ContractionLossConfig& loss, const DisplacementConfig& displacement)
    : metric_(std::move(metric)),
      opt_config_(optimizer),
      loss_(loss),
      disp_(displacement),
      optimizer_(metric_->parameters(), models::adam_options(optimizer)) {}

MetricUpdateStats MetricLearner::update(const Dynamics& f, const Controller& controller, const torch::Tensor& x,
                                        const torch::Tensor& act, const Tangents& tangents) {
  MetricUpdateStats s;
  s.beta = annealed_beta(loss_, updates_);
  const auto xi = sample_displacements(x, disp_.sigma);
  const auto d = propagate(f, controller, x, act, xi, disp_, /*differentiable=*/false, tangents);
  const auto e = energies(metric_, x, d, disp_.reduce);
  const auto l = metric_loss(e, loss_, s.beta);
  if (!metric_->config().fixed_identity) {
    optimizer_.zero_grad();
    l.total.backward();
    nn::clip_grad_norm(optimizer_.parameters(), opt_config_.grad_clip);
    optimizer_.step();
  }
  ++updates_;
  s.loss = l.total.item<double>();
  s.contract = l.contract.item<double>();
  s.symmetry = l.symmetry.item<double>();
  s.condition = l.condition.item<double>();
  s.diagnostics = diagnose(e, loss_.alpha);
  return s;
}

}  // namespace cdm::contraction
