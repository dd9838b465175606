#include "baselines/learned_ccm/dual_metric.h"

#include <vector>

#include <fmt/format.h>

#include "cdm/core/error.h"
#include "cdm/data/normalizer.h"
#include "cdm/nn/mlp.h"

namespace cdm::baselines {

void DualMetricConfig::visit(config::Visitor& v) {
  v.field("hidden", hidden, "width of each hidden (tanh) layer of the dual metric's network", config::closed(1, 8192));
  v.field("layers", layers, "number of hidden layers of the dual metric's network", config::closed(1, 16));
  v.field("w_lb", w_lb, "w_lb of W = A^T A + w_lb I: the lower bound of W's spectrum", config::positive());
  v.field("w_ub", w_ub, "upper bound of W's spectrum, learned through a hinge on z^T (W - w_ub I) z",
          config::positive());
}

void DualMetricConfig::validate() const {
  if (w_ub <= w_lb) {
    throw ConfigError(fmt::format("metric.w_ub ({}) must exceed metric.w_lb ({})", w_ub, w_lb));
  }
}

DualMetricImpl::DualMetricImpl(int64_t n, const DualMetricConfig& c) : n_(n), config_(c) {
  if (n <= 0) throw Error("DualMetric: state_dim must be positive");
  c.validate();
  in_mean = register_buffer("in_mean", torch::zeros({n}));
  in_std = register_buffer("in_std", torch::ones({n}));
  net_ = register_module(
      "net", nn::make_mlp({n, std::vector<int64_t>(static_cast<size_t>(c.layers), c.hidden), n * n,
                           nn::Activation::tanh}));
}

void DualMetricImpl::set_input_normalization(const torch::Tensor& mean, const torch::Tensor& std) {
  torch::NoGradGuard no_grad;
  in_mean.copy_(mean);
  // A numerically constant coordinate is centred, not scaled (data::input_scale).
  in_std.copy_(data::input_scale(std));
}

void DualMetricImpl::check_width(const torch::Tensor& x) const {
  if (x.size(-1) != n_) throw Error(fmt::format("DualMetric: state width {} != {}", x.size(-1), n_));
}

torch::Tensor DualMetricImpl::factor(const torch::Tensor& x) {
  check_width(x);
  auto shape = x.sizes().vec();
  shape.back() = n_;
  shape.push_back(n_);
  return net_->forward(((x - in_mean) / in_std).reshape({-1, n_})).view(shape);
}

torch::Tensor DualMetricImpl::forward(const torch::Tensor& x) {
  const auto A = factor(x);
  const auto AtA = torch::matmul(A.transpose(-1, -2), A);
  // Averaging with the transpose makes W exactly symmetric in floating point.
  return 0.5 * (AtA + AtA.transpose(-1, -2)) + config_.w_lb * torch::eye(n_, x.options());
}

models::MetricSpectrum DualMetricImpl::spectrum(const torch::Tensor& x) {
  torch::NoGradGuard no_grad;
  const auto eig = torch::linalg_eigvalsh(forward(x).to(torch::kDouble));
  models::MetricSpectrum s;
  s.lambda_min = eig.select(-1, 0).to(x.scalar_type());
  s.lambda_max = eig.select(-1, n_ - 1).to(x.scalar_type());
  s.condition = s.lambda_max / s.lambda_min;
  return s;
}

}  // namespace cdm::baselines
