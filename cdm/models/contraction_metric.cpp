#include "cdm/models/contraction_metric.h"

#include <fmt/format.h>

#include "cdm/core/error.h"
#include "cdm/data/normalizer.h"
#include "cdm/nn/extreme_eigenvalues.h"
#include "cdm/nn/mlp.h"

namespace cdm::models {

void ContractionMetricConfig::visit(config::Visitor& v) {
  v.field("hidden", hidden, "width of each hidden layer of the metric network", config::closed(1, 8192));
  v.field("layers", layers, "number of hidden layers of the metric network", config::closed(1, 16));
  v.field("epsilon", epsilon, "epsilon of M = L L^T + epsilon I (lower bound of the spectrum)", config::positive());
  v.field("diag_offset", diag_offset, "added to softplus on the diagonal of L", config::at_least(0));
  v.field("offdiag_scale", offdiag_scale, "off-diagonal entries of L are offdiag_scale * tanh(z)",
          config::at_least(0));
  v.field("max_eigenvalue", max_eigenvalue, "upper bound of the spectrum of M (0 = unbounded)", config::at_least(0));
  v.field("fixed_identity", fixed_identity, "ablation: M(x) = I, nothing learned");
}

void ContractionMetricConfig::validate() const {
  if (max_eigenvalue > 0 && max_eigenvalue <= epsilon) {
    throw ConfigError(fmt::format("metric.max_eigenvalue ({}) must exceed metric.epsilon ({}) or be 0",
                                  max_eigenvalue, epsilon));
  }
}

ContractionMetricImpl::ContractionMetricImpl(int64_t n, const ContractionMetricConfig& c) : n_(n), config_(c) {
  if (n <= 0) throw Error("ContractionMetric: state_dim must be positive");
  c.validate();
  const auto idx = torch::tril_indices(n, n);
  tril_flat_ = idx[0] * n + idx[1];
  tril_row_ = idx[0];
  tril_col_ = idx[1];
  diag_mask_ = idx[0].eq(idx[1]);
  in_mean = register_buffer("in_mean", torch::zeros({n}));
  in_std = register_buffer("in_std", torch::ones({n}));
  net_ = register_module("net", nn::make_mlp({n, std::vector<int64_t>(static_cast<size_t>(c.layers), c.hidden),
                                              n * (n + 1) / 2}));
  if (c.fixed_identity) {
    for (auto& p : net_->parameters()) p.set_requires_grad(false);
  }
}

void ContractionMetricImpl::set_input_normalization(const torch::Tensor& mean, const torch::Tensor& std) {
  torch::NoGradGuard no_grad;
  in_mean.copy_(mean);
  // A numerically constant coordinate is centred, not scaled (data::input_scale).
  in_std.copy_(data::input_scale(std));
}

void ContractionMetricImpl::check_width(const torch::Tensor& x) const {
  if (x.size(-1) != n_) throw Error(fmt::format("ContractionMetric: state width {} != {}", x.size(-1), n_));
}

torch::Tensor ContractionMetricImpl::packed_factor(const torch::Tensor& x) {
  const auto z = nn::mlp_forward(net_, (x - in_mean) / in_std);
  if (tril_flat_.device() != z.device()) {
    tril_flat_ = tril_flat_.to(z.device());
    tril_row_ = tril_row_.to(z.device());
    tril_col_ = tril_col_.to(z.device());
    diag_mask_ = diag_mask_.to(z.device());
  }
  auto vals = torch::where(diag_mask_, torch::softplus(z) + config_.diag_offset, config_.offdiag_scale * torch::tanh(z));
  if (config_.max_eigenvalue > 0) {
    const double room = config_.max_eigenvalue - config_.epsilon;
    const auto fro2 = vals.square().sum(-1, /*keepdim=*/true);
    vals = vals * torch::sqrt(room / fro2).clamp_max(1.0);
  }
  return vals;
}

torch::Tensor ContractionMetricImpl::factor(const torch::Tensor& x) {
  check_width(x);
  const auto batch_shape = x.sizes().slice(0, x.dim() - 1).vec();
  auto full_shape = batch_shape;
  full_shape.push_back(n_);
  full_shape.push_back(n_);
  if (config_.fixed_identity) return torch::eye(n_, x.options()).expand(full_shape);
  const auto vals = packed_factor(x);
  auto flat = torch::zeros({vals.numel() / vals.size(-1), n_ * n_}, vals.options());
  flat = flat.index_copy(1, tril_flat_, vals.reshape({-1, vals.size(-1)}));
  return flat.view(full_shape);
}

torch::Tensor ContractionMetricImpl::energy(const torch::Tensor& x, const torch::Tensor& xi) {
  check_width(x);
  if (xi.sizes() != x.sizes()) throw Error("ContractionMetric: displacements must have the shape of the states");
  const auto norm2 = xi.square().sum(-1);
  if (config_.fixed_identity) return norm2;
  // (Lᵀξ)_j = Σ_{i ≥ j} L_ij ξ_i over the packed entries of L.
  const auto vals = packed_factor(x);
  const auto terms = vals * xi.index_select(-1, tril_row_);
  auto shape = xi.sizes().vec();
  const auto lt_xi = torch::zeros(shape, xi.options()).index_add(-1, tril_col_, terms);
  return lt_xi.square().sum(-1) + config_.epsilon * norm2;
}

torch::Tensor ContractionMetricImpl::forward(const torch::Tensor& x) {
  if (config_.fixed_identity) return factor(x);
  const auto L = factor(x);
  const auto eye = torch::eye(n_, x.options());
  const auto LLt = torch::matmul(L, L.transpose(-1, -2));
  // Averaging with the transpose makes M exactly symmetric in floating point.
  return 0.5 * (LLt + LLt.transpose(-1, -2)) + config_.epsilon * eye;
}

MetricSpectrum ContractionMetricImpl::spectrum(const torch::Tensor& x) {
  torch::NoGradGuard no_grad;
  const auto eig = nn::extreme_eigenvalues(forward(x).to(torch::kDouble));
  MetricSpectrum s;
  s.lambda_min = eig.select(-1, 0).to(x.scalar_type());
  s.lambda_max = eig.select(-1, 1).to(x.scalar_type());
  s.condition = s.lambda_max / s.lambda_min;
  return s;
}

torch::Tensor quadratic_form(const torch::Tensor& M, const torch::Tensor& xi) {
  return (torch::matmul(M, xi.unsqueeze(-1)).squeeze(-1) * xi).sum(-1);
}

}  // namespace cdm::models
