#include "cdm/contraction/energy.h"

namespace cdm::contraction {

Energies energies(models::ContractionMetric& metric, const torch::Tensor& x, const Displacements& d,
                  const std::string& reduce) {
  Energies e;
  e.metric_now = metric->forward(x);
  e.now = models::quadratic_form(e.metric_now, d.xi);
  e.metric_next = metric->forward(d.next_state);
  const auto per_member = models::quadratic_form(e.metric_next, d.delta_next);  // [K, B]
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
