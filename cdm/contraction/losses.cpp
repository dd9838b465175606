#include "cdm/contraction/losses.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "cdm/core/error.h"
#include "cdm/nn/extreme_eigenvalues.h"

namespace cdm::contraction {

void ContractionLossConfig::visit(config::Visitor& v) {
  v.field("alpha", alpha, "contraction rate: E_{t+1} <= alpha^2 E_t counts as contracting", config::open(0, 1));
  v.field("loss_form", form,
          "hinge on E_{t+1}/E_t - alpha^2 (ratio), on E_{t+1} - alpha^2 E_t in units of the batch's mean E_t (raw), "
          "or on E_{t+1} - alpha^2 E_t in the energies' own units (difference: the paper's Eq. 16 as written)",
          {"ratio", "raw", "difference"});
  v.field("beta_start", beta_start, "softplus temperature beta at the first metric update", config::positive());
  v.field("beta_end", beta_end, "softplus temperature beta after annealing", config::positive());
  v.field("beta_anneal_updates", beta_anneal_updates, "metric updates over which beta grows geometrically",
          config::at_least(0));
  v.field("lambda_sym", lambda_sym, "weight of the symmetry penalty ||M - M^T||_F^2", config::at_least(0));
  v.field("lambda_eig", lambda_eig, "weight of the condition-number penalty (lambda_max/lambda_min)^2",
          config::at_least(0));
  v.field("regularize_metric", regularize_metric, "ablation: false drops the symmetry and condition penalties");
}

void ContractionLossConfig::validate() const {
  if (beta_end < beta_start) {
    throw ConfigError(fmt::format("contraction.beta_end ({}) must be >= contraction.beta_start ({})", beta_end,
                                  beta_start));
  }
}

double annealed_beta(const ContractionLossConfig& c, int64_t update) {
  const double t = c.beta_anneal_updates <= 0
                       ? 1.0
                       : std::min(1.0, static_cast<double>(update) / static_cast<double>(c.beta_anneal_updates));
  return c.beta_start * std::pow(c.beta_end / c.beta_start, t);
}

torch::Tensor contraction_loss(const torch::Tensor& e_now, const torch::Tensor& e_next, double alpha, double beta,
                               const std::string& form) {
  const double a2 = alpha * alpha;
  if (form == "raw") {
    // The paper's gap, measured in units of the batch's mean E_t: the energies are O(σ²) ≈ 1e-4,
    // where softplus(β·gap)/β would sit at log(2)/β for every pair. Like the ratio form the loss is
    // then invariant to a common scale of M; unlike it, pairs weigh in proportion to their energy.
    const auto scale = e_now.mean().clamp_min(1e-30);
    return torch::softplus((e_next - a2 * e_now) / scale, beta).mean();
  }
  if (form == "difference") {
    // Eq. 16 as the paper writes it: E[(1/β)·softplus(β·(E_{t+1} − α²E_t))]. With energies of order
    // σ² the argument is tiny and the loss sits near log(2)/β, its gradient β/2-weighted and linear.
    return torch::softplus(e_next - a2 * e_now, beta).mean();
  }
  return torch::softplus(e_next / e_now - a2, beta).mean();
}

torch::Tensor symmetry_penalty(const torch::Tensor& M) {
  return (M - M.transpose(-1, -2)).square().sum({-1, -2}).mean();
}

torch::Tensor condition_penalty(const torch::Tensor& M) {
  const auto eig = nn::extreme_eigenvalues(M);
  return (eig.select(-1, 1) / eig.select(-1, 0)).square().mean();
}

MetricLoss metric_loss(const Energies& e, const ContractionLossConfig& c, double beta) {
  MetricLoss l;
  l.contract = contraction_loss(e.now, e.next, c.alpha, beta, c.form);
  l.symmetry = symmetry_penalty(e.metric_now);
  l.total = l.contract;
  if (c.regularize_metric) {
    l.condition = condition_penalty(e.metric_now);
    l.total = l.total + c.lambda_sym * l.symmetry + c.lambda_eig * l.condition;
  } else {
    l.condition = torch::zeros({}, e.now.options());
  }
  return l;
}

}  // namespace cdm::contraction
