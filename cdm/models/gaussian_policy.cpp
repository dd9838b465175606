#include "cdm/models/gaussian_policy.h"

#include <algorithm>
#include <cmath>

#include "cdm/core/error.h"
#include "cdm/nn/mlp.h"

namespace cdm::models {

GaussianPolicyImpl::GaussianPolicyImpl(const GaussianPolicyOptions& o) : options_(o) {
  if (o.obs_dim <= 0 || o.act_dim <= 0) throw Error("GaussianPolicy: obs_dim and act_dim must be positive");
  if (!(o.log_std_min < o.log_std_max)) throw Error("GaussianPolicy: log_std_min must be below log_std_max");
  std::vector<double> lo = o.act_low, hi = o.act_high;
  if (lo.empty()) lo.assign(static_cast<size_t>(o.act_dim), -1.0);
  if (hi.empty()) hi.assign(static_cast<size_t>(o.act_dim), 1.0);
  if (static_cast<int64_t>(lo.size()) != o.act_dim || static_cast<int64_t>(hi.size()) != o.act_dim) {
    throw Error("GaussianPolicy: action bounds must have act_dim entries");
  }
  auto s = torch::empty({o.act_dim}), c = torch::empty({o.act_dim});
  for (int64_t j = 0; j < o.act_dim; ++j) {
    if (!(hi[j] > lo[j])) throw Error("GaussianPolicy: every action upper bound must exceed its lower bound");
    s[j] = 0.5 * (hi[j] - lo[j]);
    c[j] = 0.5 * (hi[j] + lo[j]);
  }
  scale = register_buffer("scale", s);
  center = register_buffer("center", c);
  net_ = register_module("net", nn::make_mlp({o.obs_dim, o.hidden, 2 * o.act_dim}));
}

std::pair<torch::Tensor, torch::Tensor> GaussianPolicyImpl::distribution(const torch::Tensor& obs) {
  auto out = net_->forward(obs).chunk(2, -1);
  return {out[0], out[1].clamp(options_.log_std_min, options_.log_std_max)};
}

torch::Tensor GaussianPolicyImpl::squashed_log_prob(const torch::Tensor& eps, const torch::Tensor& log_std,
                                                    const torch::Tensor& u, const torch::Tensor& scale) {
  constexpr double kHalfLog2Pi = 0.91893853320467274178;
  const auto gauss = -0.5 * eps.square() - log_std - kHalfLog2Pi;
  const auto log_dtanh = 2.0 * (std::log(2.0) - u - torch::softplus(-2.0 * u));
  return (gauss - log_dtanh - scale.log()).sum(-1);
}

PolicySample GaussianPolicyImpl::sample(const torch::Tensor& obs) {
  auto [mean, log_std] = distribution(obs);
  const auto eps = torch::randn_like(mean);
  const auto u = mean + log_std.exp() * eps;
  PolicySample s;
  s.action = torch::addcmul(center, scale, torch::tanh(u));
  s.log_prob = squashed_log_prob(eps, log_std, u, scale);
  s.mean_action = torch::addcmul(center, scale, torch::tanh(mean));
  return s;
}

torch::Tensor GaussianPolicyImpl::mean_action(const torch::Tensor& obs) {
  return torch::addcmul(center, scale, torch::tanh(distribution(obs).first));
}

void GaussianPolicyImpl::act_into(const double* obs, double* action, bool deterministic) {
  torch::NoGradGuard no_grad;
  const int64_t n = options_.obs_dim, m = options_.act_dim;
  // A copy of the handle: parameters() returns a temporary vector.
  const torch::Tensor weight = net_->parameters().front();
  if (weight.device().is_cpu() && weight.scalar_type() == torch::kFloat) {
    if (!obs_row_.defined()) {
      obs_row_ = torch::empty({1, n}, weight.options());
      eps_row_ = torch::empty({1, m}, weight.options());
      act_row_ = torch::empty({1, m}, weight.options());
    }
    float* o = obs_row_.data_ptr<float>();
    for (int64_t j = 0; j < n; ++j) o[j] = static_cast<float>(obs[j]);
    // The kernels of sample() and mean_action(), in place on the workspace's output.
    const auto& out = workspace_.forward(net_, obs_row_);
    auto u = out.narrow(1, 0, m);
    if (!deterministic) {
      auto step = out.narrow(1, m, m);
      step.clamp_(options_.log_std_min, options_.log_std_max).exp_().mul_(eps_row_.normal_());
      u.add_(step);
    }
    torch::addcmul_out(act_row_, center, scale, u.tanh_());
    const float* a = act_row_.data_ptr<float>();
    for (int64_t j = 0; j < m; ++j) action[j] = static_cast<double>(a[j]);
    return;
  }
  const auto o = torch::from_blob(const_cast<double*>(obs), {1, n}, torch::kDouble).to(weight.options());
  const auto a = (deterministic ? mean_action(o) : sample(o).action).to(torch::kCPU, torch::kDouble).contiguous();
  std::copy_n(a.data_ptr<double>(), m, action);
}

std::pair<torch::Tensor, torch::Tensor> GaussianPolicyImpl::mean_action_tangent(const torch::Tensor& obs,
                                                                                const torch::Tensor& d_obs) {
  const auto [out, d_out] = nn::mlp_forward_tangent(net_, obs, d_obs);
  const int64_t m = options_.act_dim;
  const auto t = torch::tanh(out.narrow(-1, 0, m));
  const auto d_mean = d_out.narrow(-1, 0, m);
  return {torch::addcmul(center, scale, t), scale * (1 - t.square()) * d_mean};
}

}  // namespace cdm::models
