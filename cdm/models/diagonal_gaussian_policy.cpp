#include "cdm/models/diagonal_gaussian_policy.h"

#include <cmath>

#include <fmt/format.h>

#include "cdm/core/error.h"
#include "cdm/nn/mlp.h"

namespace cdm::models {
namespace {
const double kLogSqrt2Pi = 0.5 * std::log(2.0 * M_PI);
}

DiagonalGaussianPolicyImpl::DiagonalGaussianPolicyImpl(const DiagonalGaussianPolicyOptions& o) : options_(o) {
  if (o.obs_dim <= 0 || o.act_dim <= 0) {
    throw Error(fmt::format("DiagonalGaussianPolicy: obs_dim ({}) and act_dim ({}) must be positive", o.obs_dim,
                            o.act_dim));
  }
  net_ = nn::make_mlp({o.obs_dim, o.hidden, o.act_dim, nn::Activation::tanh});
  nn::orthogonal_init(net_, std::sqrt(2.0), 0.01);
  register_module("net", net_);
  log_std = register_parameter("log_std", torch::full({o.act_dim}, o.init_log_std));
}

torch::Tensor DiagonalGaussianPolicyImpl::mean(const torch::Tensor& obs) { return net_->forward(obs); }

torch::Tensor DiagonalGaussianPolicyImpl::gaussian_log_prob(const torch::Tensor& mean, const torch::Tensor& log_std,
                                                            const torch::Tensor& act) {
  const auto z = (act - mean) * torch::exp(-log_std);
  return (-0.5 * z.square() - log_std - kLogSqrt2Pi).sum(-1);
}

torch::Tensor DiagonalGaussianPolicyImpl::log_prob(const torch::Tensor& obs, const torch::Tensor& act) {
  return gaussian_log_prob(mean(obs), log_std, act);
}

std::pair<torch::Tensor, torch::Tensor> DiagonalGaussianPolicyImpl::sample(const torch::Tensor& obs) {
  torch::NoGradGuard no_grad;
  const auto mu = mean(obs);
  const auto act = mu + torch::randn_like(mu) * torch::exp(log_std);
  return {act, gaussian_log_prob(mu, log_std, act)};
}

torch::Tensor DiagonalGaussianPolicyImpl::entropy() const { return (log_std + 0.5 + kLogSqrt2Pi).sum(); }

torch::Tensor DiagonalGaussianPolicyImpl::kl(const torch::Tensor& mean0, const torch::Tensor& log_std0,
                                             const torch::Tensor& mean1, const torch::Tensor& log_std1) {
  const auto var0 = torch::exp(2.0 * log_std0), var1 = torch::exp(2.0 * log_std1);
  return (log_std1 - log_std0 + (var0 + (mean0 - mean1).square()) / (2.0 * var1) - 0.5).sum(-1);
}

ValueNetworkImpl::ValueNetworkImpl(int64_t obs_dim, const std::vector<int64_t>& hidden) {
  net_ = nn::make_mlp({obs_dim, hidden, 1, nn::Activation::tanh});
  nn::orthogonal_init(net_, std::sqrt(2.0), 1.0);
  register_module("net", net_);
}

torch::Tensor ValueNetworkImpl::forward(const torch::Tensor& obs) { return net_->forward(obs).squeeze(-1); }

}  // namespace cdm::models
