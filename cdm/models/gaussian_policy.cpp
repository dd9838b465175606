#include "cdm/models/gaussian_policy.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "cdm/core/error.h"
#include "cdm/core/shape.h"
#include "cdm/nn/mlp.h"

namespace cdm::models {
namespace {
constexpr double kHalfLog2Pi = 0.91893853320467274178;
}  // namespace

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
  auto out = nn::mlp_forward(net_, obs).chunk(2, -1);
  return {out[0], out[1].clamp(options_.log_std_min, options_.log_std_max)};
}

torch::Tensor GaussianPolicyImpl::squashed_log_prob(const torch::Tensor& eps, const torch::Tensor& log_std,
                                                    const torch::Tensor& u, const torch::Tensor& scale) {
  const auto gauss = -0.5 * eps.square() - log_std - kHalfLog2Pi;
  const auto log_dtanh = 2.0 * (std::log(2.0) - u - torch::softplus(-2.0 * u));
  return (gauss - log_dtanh - scale.log()).sum(-1);
}

namespace {

// The sample's three outputs from the network's mean and unclamped log-std, ε, the action centre
// and scale, in tensor ops (any device and type, differentiable to any order).
PolicySample composite_sample(const torch::Tensor& mean, const torch::Tensor& raw_log_std, const torch::Tensor& eps,
                              const torch::Tensor& center, const torch::Tensor& scale, double lo, double hi) {
  const auto log_std = raw_log_std.clamp(lo, hi);
  const auto u = mean + log_std.exp() * eps;
  PolicySample s;
  s.action = torch::addcmul(center, scale, torch::tanh(u));
  s.log_prob = GaussianPolicyImpl::squashed_log_prob(eps, log_std, u, scale);
  s.mean_action = torch::addcmul(center, scale, torch::tanh(mean));
  return s;
}

float stable_softplus(float x) { return std::max(x, 0.0f) + std::log1p(std::exp(-std::abs(x))); }

}  // namespace

void GaussianPolicyImpl::sample_rows(const float* mu, int64_t ld_mean, const float* r, int64_t ld_raw, const float* e,
                                     const float* c, const float* sc, int64_t B, int64_t m, double lo, double hi,
                                     float* a, float* lp, float* ma) {
  const float flo = static_cast<float>(lo), fhi = static_cast<float>(hi), log2 = std::log(2.0f);
  float log_scale = 0.0f;
  for (int64_t j = 0; j < m; ++j) log_scale += std::log(sc[j]);
  for (int64_t i = 0; i < B; ++i) {
    float sum = -static_cast<float>(static_cast<double>(m) * kHalfLog2Pi) - log_scale;
    for (int64_t j = 0; j < m; ++j) {
      const int64_t k = i * m + j;
      const float mean = mu[i * ld_mean + j];
      const float ls = std::min(std::max(r[i * ld_raw + j], flo), fhi);
      const float u = mean + std::exp(ls) * e[k];
      a[k] = c[j] + sc[j] * std::tanh(u);
      if (ma != nullptr) ma[k] = c[j] + sc[j] * std::tanh(mean);
      sum += -0.5f * e[k] * e[k] - ls - 2.0f * (log2 - u - stable_softplus(-2.0f * u));
    }
    if (lp != nullptr) lp[i] = sum;
  }
}

void GaussianPolicyImpl::sample_rows_backward(const float* mu, int64_t ld_mean, const float* r, int64_t ld_raw,
                                              const float* e, const float* sc, int64_t B, int64_t m, double lo,
                                              double hi, const float* g_action, const float* g_log_prob,
                                              const float* g_mean_action, float* g_mean, int64_t ld_g_mean,
                                              float* g_raw, int64_t ld_g_raw) {
  const float flo = static_cast<float>(lo), fhi = static_cast<float>(hi);
  for (int64_t i = 0; i < B; ++i) {
    const float g_lp = g_log_prob != nullptr ? g_log_prob[i] : 0.0f;
    for (int64_t j = 0; j < m; ++j) {
      const int64_t k = i * m + j;
      const float mean = mu[i * ld_mean + j], raw = r[i * ld_raw + j];
      const float ls = std::min(std::max(raw, flo), fhi), std_ = std::exp(ls);
      const float t = std::tanh(mean + std_ * e[k]);
      // d log π / du = 2 tanh(u); d a / du = s (1 − tanh²(u)).
      const float g_u = (g_action != nullptr ? g_action[k] * sc[j] * (1.0f - t * t) : 0.0f) + g_lp * 2.0f * t;
      float g = g_u;
      if (g_mean_action != nullptr) {
        const float tm = std::tanh(mean);
        g += g_mean_action[k] * sc[j] * (1.0f - tm * tm);
      }
      g_mean[i * ld_g_mean + j] = g;
      // Through the clamp where the raw value lies within its bounds (as clamp's gradient).
      g_raw[i * ld_g_raw + j] = raw >= flo && raw <= fhi ? g_u * std_ * e[k] - g_lp : 0.0f;
    }
  }
}

namespace {

// composite_sample as one node on contiguous float32 CPU tensors [B, m]: one loop forward, one loop
// backward (a double backward goes through the composite ops instead).
class SampleFunction : public torch::autograd::Function<SampleFunction> {
 public:
  static torch::autograd::variable_list forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& mean,
                                                const torch::Tensor& raw_log_std, const torch::Tensor& eps,
                                                const torch::Tensor& center, const torch::Tensor& scale, double lo,
                                                double hi) {
    const int64_t B = mean.size(0), m = mean.size(1);
    auto action = torch::empty_like(mean), mean_action = torch::empty_like(mean);
    auto log_prob = torch::empty({B}, mean.options());
    GaussianPolicyImpl::sample_rows(mean.data_ptr<float>(), m, raw_log_std.data_ptr<float>(), m,
                                    eps.data_ptr<float>(), center.data_ptr<float>(), scale.data_ptr<float>(), B, m, lo,
                                    hi, action.data_ptr<float>(), log_prob.data_ptr<float>(),
                                    mean_action.data_ptr<float>());
    ctx->save_for_backward({mean, raw_log_std, eps, center, scale});
    ctx->saved_data["lo"] = lo;
    ctx->saved_data["hi"] = hi;
    return {action, log_prob, mean_action};
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto &mean = saved[0], &raw = saved[1], &eps = saved[2], &center = saved[3], &scale = saved[4];
    const double lo = ctx->saved_data["lo"].toDouble(), hi = ctx->saved_data["hi"].toDouble();
    torch::Tensor g_mean, g_raw;
    if (torch::GradMode::is_enabled()) {
      // create_graph: differentiate the composite ops, whose graph a further backward can follow.
      const auto s = composite_sample(mean, raw, eps, center, scale, lo, hi);
      std::vector<torch::Tensor> outs, gs;
      const torch::Tensor all[3] = {s.action, s.log_prob, s.mean_action};
      for (int i = 0; i < 3; ++i) {
        if (grads[i].defined()) outs.push_back(all[i]), gs.push_back(grads[i]);
      }
      const auto g = torch::autograd::grad(outs, {mean, raw}, gs, /*retain_graph=*/true, /*create_graph=*/true,
                                           /*allow_unused=*/true);
      g_mean = g[0];
      g_raw = g[1];
    } else {
      const int64_t B = mean.size(0), m = mean.size(1);
      g_mean = torch::empty_like(mean);
      g_raw = torch::empty_like(raw);
      const auto ga = grads[0].defined() ? grads[0].contiguous() : torch::Tensor();
      const auto glp = grads[1].defined() ? grads[1].contiguous() : torch::Tensor();
      const auto gma = grads[2].defined() ? grads[2].contiguous() : torch::Tensor();
      GaussianPolicyImpl::sample_rows_backward(
          mean.data_ptr<float>(), m, raw.data_ptr<float>(), m, eps.data_ptr<float>(), scale.data_ptr<float>(), B, m, lo,
          hi, ga.defined() ? ga.data_ptr<float>() : nullptr, glp.defined() ? glp.data_ptr<float>() : nullptr,
          gma.defined() ? gma.data_ptr<float>() : nullptr, g_mean.data_ptr<float>(), m, g_raw.data_ptr<float>(), m);
    }
    return {g_mean, g_raw, torch::Tensor(), torch::Tensor(), torch::Tensor(), torch::Tensor(), torch::Tensor()};
  }
};

bool fused_sample_applies(const torch::Tensor& mean, const torch::Tensor& raw, const torch::Tensor& center) {
  return mean.dim() == 2 && mean.device().is_cpu() && mean.scalar_type() == torch::kFloat &&
         raw.scalar_type() == torch::kFloat && center.scalar_type() == torch::kFloat && center.device().is_cpu();
}

}  // namespace

PolicySample GaussianPolicyImpl::sample(const torch::Tensor& obs) {
  const auto out = nn::mlp_forward(net_, obs).chunk(2, -1);
  const auto eps = torch::randn_like(out[0]);
  return sample_from(out[0], out[1], eps);
}

PolicySample GaussianPolicyImpl::sample_from(const torch::Tensor& mean, const torch::Tensor& raw_log_std,
                                             const torch::Tensor& eps) {
  const int64_t m = options_.act_dim;
  if (!mean.defined() || !raw_log_std.defined() || !eps.defined() || mean.dim() < 1 || mean.size(-1) != m ||
      raw_log_std.sizes() != mean.sizes() || eps.sizes() != mean.sizes() ||
      raw_log_std.scalar_type() != mean.scalar_type() || eps.scalar_type() != mean.scalar_type() ||
      raw_log_std.device() != mean.device() || eps.device() != mean.device()) {
    throw Error(fmt::format("GaussianPolicy::sample_from: mean, raw log-std and eps must share one shape [.., {}], "
                            "type and device; got {}, {}, {}",
                            m, shape_of(mean), shape_of(raw_log_std), shape_of(eps)));
  }
  const double lo = options_.log_std_min, hi = options_.log_std_max;
  if (!fused_sample_applies(mean, raw_log_std, center)) {
    return composite_sample(mean, raw_log_std, eps, center, scale, lo, hi);
  }
  const auto out = SampleFunction::apply(mean.contiguous(), raw_log_std.contiguous(), eps.contiguous(),
                                         center.contiguous(), scale.contiguous(), lo, hi);
  return {out[0], out[1], out[2]};
}

PolicySample GaussianPolicyImpl::composite_sample_from(const torch::Tensor& mean, const torch::Tensor& raw_log_std,
                                                       const torch::Tensor& eps) {
  return composite_sample(mean, raw_log_std, eps, center, scale, options_.log_std_min, options_.log_std_max);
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
    // The kernels of sample() and mean_action() on the workspace's output.
    const auto& out = workspace_.forward(net_, obs_row_);
    if (deterministic) {
      torch::addcmul_out(act_row_, center, scale, out.narrow(1, 0, m).tanh_());
    } else {
      // sample()'s kernel on the workspace's output.
      const float* row = out.data_ptr<float>();
      sample_rows(row, 2 * m, row + m, 2 * m, eps_row_.normal_().data_ptr<float>(), center.data_ptr<float>(),
                  scale.data_ptr<float>(), 1, m, options_.log_std_min, options_.log_std_max, act_row_.data_ptr<float>(),
                  nullptr, nullptr);
    }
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
