#include "cdm/contraction/stability.h"

#include <algorithm>

#include <fmt/format.h>

#include "cdm/core/error.h"
#include "cdm/nn/mlp.h"

namespace cdm::contraction {

void StabilityConfig::visit(config::Visitor& v) {
  v.field("beta_stab_init", beta_stab_init, "initial weight of the policy's stability term; 0 disables it",
          config::at_least(0));
  v.field("beta_stab_min", beta_stab_min, "lower bound of the adaptive stability weight", config::at_least(0));
  v.field("beta_stab_max", beta_stab_max, "upper bound of the adaptive stability weight", config::positive());
  v.field("decay", decay, "factor applied to beta_stab when the evaluation return improved", config::positive());
  v.field("increase", increase, "factor applied to beta_stab otherwise", config::positive());
  v.field("adaptive", adaptive, "adapt beta_stab to the evaluation return; false keeps beta_stab_init");
}

void StabilityConfig::validate() const {
  if (beta_stab_min > beta_stab_max) {
    throw ConfigError(fmt::format("stability.beta_stab_min ({}) exceeds stability.beta_stab_max ({})", beta_stab_min,
                                  beta_stab_max));
  }
}

AdaptiveStabilityWeight::AdaptiveStabilityWeight(const StabilityConfig& c) : config_(c), value_(c.beta_stab_init) {}

void AdaptiveStabilityWeight::update(double ret) {
  if (config_.adaptive && value_ > 0.0 && has_return_) {
    value_ *= ret > last_return_ ? config_.decay : config_.increase;
    value_ = std::clamp(value_, config_.beta_stab_min, config_.beta_stab_max);
  }
  last_return_ = ret;
  has_return_ = true;
}

void AdaptiveStabilityWeight::set_state(const State& s) {
  value_ = s.value;
  last_return_ = s.last_return;
  has_return_ = s.has_return;
}

torch::Tensor policy_stability_term(models::ContractionMetric& metric, const Dynamics& f, const Controller& controller,
                                    const torch::Tensor& x, const torch::Tensor& act, const DisplacementConfig& disp,
                                    const ContractionLossConfig& loss, double beta, const Tangents& tangents) {
  const auto xi = sample_displacements(x, disp.sigma);
  const auto d = propagate(f, controller, x, act, xi, disp, /*differentiable=*/true, tangents);
  nn::FrozenParameters frozen(*metric);
  const auto e = energies(metric, x, d, disp.reduce, /*with_metric=*/false);
  return contraction_loss(e.now, e.next, loss.alpha, beta, loss.form);
}

}  // namespace cdm::contraction
