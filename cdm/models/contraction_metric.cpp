#include "cdm/models/contraction_metric.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "cdm/core/error.h"
#include "cdm/data/normalizer.h"
#include "cdm/models/fused_metric_energy.h"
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
  move_indices(z.device());
  auto vals = torch::where(diag_mask_, torch::softplus(z) + config_.diag_offset, config_.offdiag_scale * torch::tanh(z));
  if (config_.max_eigenvalue > 0) {
    const double room = config_.max_eigenvalue - config_.epsilon;
    const auto fro2 = vals.square().sum(-1, /*keepdim=*/true);
    vals = vals * torch::sqrt(room / fro2).clamp_max(1.0);
  }
  return vals;
}

void ContractionMetricImpl::move_indices(const torch::Device& device) {
  if (tril_flat_.device() == device) return;
  tril_flat_ = tril_flat_.to(device);
  tril_row_ = tril_row_.to(device);
  tril_col_ = tril_col_.to(device);
  diag_mask_ = diag_mask_.to(device);
}

torch::Tensor ContractionMetricImpl::unpack(const torch::Tensor& packed) {
  move_indices(packed.device());
  auto shape = packed.sizes().slice(0, packed.dim() - 1).vec();
  shape.push_back(n_);
  shape.push_back(n_);
  auto flat = torch::zeros({packed.numel() / packed.size(-1), n_ * n_}, packed.options());
  flat = flat.index_copy(1, tril_flat_, packed.reshape({-1, packed.size(-1)}));
  return flat.view(shape);
}

torch::Tensor ContractionMetricImpl::factor(const torch::Tensor& x) {
  check_width(x);
  const auto batch_shape = x.sizes().slice(0, x.dim() - 1).vec();
  auto full_shape = batch_shape;
  full_shape.push_back(n_);
  full_shape.push_back(n_);
  if (config_.fixed_identity) return torch::eye(n_, x.options()).expand(full_shape);
  return unpack(packed_factor(x));
}

torch::Tensor ContractionMetricImpl::energy(const torch::Tensor& x, const torch::Tensor& xi) {
  check_width(x);
  if (xi.sizes() != x.sizes()) throw Error("ContractionMetric: displacements must have the shape of the states");
  if (config_.fixed_identity) return xi.square().sum(-1);
  return energy_from_factor(packed_factor(x), xi);
}

torch::Tensor ContractionMetricImpl::energy_from_factor(const torch::Tensor& packed, const torch::Tensor& xi) {
  // (Lᵀξ)_j = Σ_{i ≥ j} L_ij ξ_i over the packed entries of L.
  const auto terms = packed * xi.index_select(-1, tril_row_);
  const auto lt_xi = torch::zeros(xi.sizes(), xi.options()).index_add(-1, tril_col_, terms);
  return lt_xi.square().sum(-1) + config_.epsilon * xi.square().sum(-1);
}

MetricEnergies ContractionMetricImpl::energies(const torch::Tensor& x, const torch::Tensor& xi,
                                               const torch::Tensor& next, const torch::Tensor& delta) {
  check_width(x);
  check_width(next);
  if (x.dim() != 2 || xi.sizes() != x.sizes() || delta.sizes() != next.sizes()) {
    throw Error(fmt::format("ContractionMetric::energies: expects x, xi [B, n] and next, delta of one shape [.., n] "
                            "(got x {}, xi {}, next {}, delta {})",
                            fmt::join(x.sizes(), "x"), fmt::join(xi.sizes(), "x"), fmt::join(next.sizes(), "x"),
                            fmt::join(delta.sizes(), "x")));
  }
  if (config_.fixed_identity) return {xi.square().sum(-1), delta.square().sum(-1), torch::Tensor()};
  const auto batch_shape = next.sizes().slice(0, next.dim() - 1);
  if (x.device().is_cpu() && x.scalar_type() == torch::kFloat) {
    MetricEnergyLayers layers;
    if (fused_layers(layers)) {
      const auto flat_next = next.reshape({-1, n_}), flat_delta = delta.reshape({-1, n_});
      if (fused_metric_energy_supported(layers, x, xi, flat_next, flat_delta)) {
        auto e = fused_metric_energy(layers, x, xi, flat_next, flat_delta);
        return {e.now, e.next.view(batch_shape), e.factor_now};
      }
    }
  }
  const auto factor_now = packed_factor(x);
  return {energy_from_factor(factor_now, xi), energy_from_factor(packed_factor(next), delta), factor_now};
}

bool ContractionMetricImpl::fused_layers(MetricEnergyLayers& layers) const {
  // Linear layers with biases and a ReLU after every one but the last.
  const auto children = net_->children();
  for (size_t i = 0; i < children.size(); ++i) {
    const bool last = i + 1 == children.size();
    const auto* lin = children[i]->as<torch::nn::Linear>();
    if (lin == nullptr || !lin->bias.defined()) return false;
    layers.weight.push_back(lin->weight);
    layers.bias.push_back(lin->bias);
    if (last) break;
    if (children[++i]->as<torch::nn::ReLU>() == nullptr || i + 1 == children.size()) return false;
  }
  layers.in_mean = in_mean;
  layers.in_std = in_std;
  layers.diag_offset = config_.diag_offset;
  layers.offdiag_scale = config_.offdiag_scale;
  layers.epsilon = config_.epsilon;
  layers.room = config_.max_eigenvalue > 0 ? config_.max_eigenvalue - config_.epsilon : 0.0;
  return true;
}

torch::Tensor ContractionMetricImpl::metric_from_factor(const torch::Tensor& packed) {
  const auto L = unpack(packed);
  const auto LLt = torch::matmul(L, L.transpose(-1, -2));
  // Averaging with the transpose makes M exactly symmetric in floating point.
  return 0.5 * (LLt + LLt.transpose(-1, -2)) + config_.epsilon * torch::eye(n_, packed.options());
}

torch::Tensor ContractionMetricImpl::forward(const torch::Tensor& x) {
  if (config_.fixed_identity) return factor(x);
  check_width(x);
  return metric_from_factor(packed_factor(x));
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
