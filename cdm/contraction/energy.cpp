#include "cdm/contraction/energy.h"

#include <fmt/format.h>

#include "cdm/core/error.h"

namespace cdm::contraction {

Energies energies(models::ContractionMetric& metric, const torch::Tensor& x, const Displacements& d,
                  const std::string& reduce, bool with_metric) {
  Energies e;
  const auto m = metric->energies(x, d.xi, d.next_state, d.delta_next);
  e.now = m.now;
  if (with_metric) {
    e.metric_now = m.factor_now.defined() ? metric->metric_from_factor(m.factor_now) : metric->forward(x);
  }
  const auto& per_member = m.next;  // [K, B]
  if (reduce == "weighted" && per_member.size(0) != 1) {
    throw Error(fmt::format("displacement.reduce = weighted needs the combined model's prediction (one member, "
                            "combined_dynamics()); got {} members",
                            per_member.size(0)));
  }
  e.next = reduce == "max" ? std::get<0>(per_member.max(0)) : per_member.mean(0);
  return e;
}

ContractionDiagnostics diagnose(const Energies& e, double alpha) {
  torch::NoGradGuard no_grad;
  ContractionDiagnostics out;
  out.contraction_rate = e.next.le(alpha * alpha * e.now).to(torch::kDouble).mean().item<double>();
  out.energy_ratio = (e.next / e.now).to(torch::kDouble).mean().item<double>();
  return out;
}

}  // namespace cdm::contraction
