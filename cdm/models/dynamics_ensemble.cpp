#include "cdm/models/dynamics_ensemble.h"

#include <string>

#include "cdm/core/error.h"
#include "cdm/data/normalizer.h"
#include "cdm/nn/batch_norm_relu_dropout.h"
#include "cdm/nn/fused_tangent.h"
#include "cdm/nn/gemm.h"

namespace cdm::models {
namespace {
constexpr double kBnEps = 1e-5;
constexpr double kBnMomentum = 0.1;
constexpr double kMinStd = 1e-6;
}  // namespace

void DynamicsEnsembleConfig::visit(config::Visitor& v) {
  v.field("members", members, "ensemble size K", config::closed(1, 64));
  v.field("hidden", hidden, "width of each hidden layer", config::closed(1, 8192));
  v.field("layers", layers, "number of hidden layers", config::closed(1, 16));
  v.field("batch_norm", batch_norm, "batch normalisation after each hidden layer, per member");
  v.field("dropout", dropout, "dropout probability after each hidden layer", config::closed_open(0, 1));
  v.field("learn_weights", learn_weights, "learn the members' combination weights softmax(w); false = uniform");
  v.field("sampling", sampling, "next state in model rollouts: a random member per row, or the weighted mean",
          {"random_member", "weighted_mean"});
  v.field("noise", noise,
          "model-error study: N(0, (noise * state std)^2) added to every simulated next state (0 = none)",
          config::closed(0, 100));
}

DynamicsEnsembleImpl::DynamicsEnsembleImpl(int64_t obs_dim, int64_t act_dim, const DynamicsEnsembleConfig& c)
    : obs_dim_(obs_dim), act_dim_(act_dim), config_(c) {
  if (obs_dim <= 0 || act_dim <= 0) throw Error("DynamicsEnsemble: obs_dim and act_dim must be positive");
  const int64_t K = c.members, W = c.hidden;
  int64_t width = obs_dim + act_dim;
  for (int i = 0; i < c.layers; ++i) {
    const std::string s = std::to_string(i);
    hidden_.push_back(register_module("hidden" + s, nn::EnsembleLinear(K, width, W)));
    if (c.batch_norm) {
      bn_gamma_.push_back(register_parameter("bn" + s + "_gamma", torch::ones({K, 1, W})));
      bn_beta_.push_back(register_parameter("bn" + s + "_beta", torch::zeros({K, 1, W})));
      bn_mean_.push_back(register_buffer("bn" + s + "_running_mean", torch::zeros({K, 1, W})));
      bn_var_.push_back(register_buffer("bn" + s + "_running_var", torch::ones({K, 1, W})));
    }
    width = W;
  }
  out_ = register_module("out", nn::EnsembleLinear(K, width, obs_dim));
  logits_ = register_parameter("weight_logits", torch::zeros({K}), c.learn_weights);
  in_mean = register_buffer("in_mean", torch::zeros({obs_dim + act_dim}));
  in_std = register_buffer("in_std", torch::ones({obs_dim + act_dim}));
  out_mean = register_buffer("out_mean", torch::zeros({obs_dim}));
  out_std = register_buffer("out_std", torch::ones({obs_dim}));
}

void DynamicsEnsembleImpl::update_running_stats(size_t i, const torch::Tensor& mean, const torch::Tensor& var,
                                                int64_t n) {
  torch::NoGradGuard no_grad;
  const double rows = static_cast<double>(n);
  bn_mean_[i].lerp_(mean.detach(), kBnMomentum);
  bn_var_[i].lerp_(var.detach() * (rows / std::max(rows - 1.0, 1.0)), kBnMomentum);
}

// Batch normalisation over the batch dimension of each member, written as plain tensor
// operations so that forward-mode and double-backward differentiation pass through it.
torch::Tensor DynamicsEnsembleImpl::batch_norm(size_t i, const torch::Tensor& h) {
  if (is_training()) {
    const auto var_mean = torch::var_mean(h, {1}, /*unbiased=*/false, /*keepdim=*/true);
    const auto& var = std::get<0>(var_mean);
    const auto& mean = std::get<1>(var_mean);
    update_running_stats(i, mean, var, h.size(1));
    const auto scale = bn_gamma_[i] * torch::rsqrt(var + kBnEps);
    return torch::addcmul(bn_beta_[i], h - mean, scale);
  }
  const auto [scale, shift] = eval_batch_norm(i);
  return torch::addcmul(shift, h, scale);
}

std::pair<torch::Tensor, torch::Tensor> DynamicsEnsembleImpl::eval_batch_norm(size_t i) const {
  const auto scale = bn_gamma_[i] * torch::rsqrt(bn_var_[i] + kBnEps);
  return {scale, bn_beta_[i] - bn_mean_[i] * scale};
}

torch::Tensor DynamicsEnsembleImpl::forward_normalized(const torch::Tensor& input) {
  auto h = input;
  const bool drop = is_training() && config_.dropout > 0.0;
  for (size_t i = 0; i < hidden_.size(); ++i) {
    h = hidden_[i]->forward(h);
    if (config_.batch_norm && is_training() && nn::batch_norm_relu_dropout_supported(h)) {
      // Training (first-order gradients only): the fused node.
      auto fused = nn::batch_norm_relu_dropout(h, bn_gamma_[i], bn_beta_[i], config_.dropout, kBnEps);
      update_running_stats(i, fused.batch_mean, fused.batch_var, h.size(1));
      h = fused.output;
      continue;
    }
    if (config_.batch_norm) h = batch_norm(i, h);
    h = torch::relu(h);
    if (drop) h = torch::dropout(h, config_.dropout, /*train=*/true);
  }
  return out_->forward(h);
}

torch::Tensor DynamicsEnsembleImpl::normalize_input(const torch::Tensor& obs, const torch::Tensor& act) const {
  return (torch::cat({obs, act}, -1) - in_mean) / data::input_scale(in_std);
}

torch::Tensor DynamicsEnsembleImpl::normalize_target(const torch::Tensor& obs, const torch::Tensor& next_obs) const {
  return (next_obs - obs - out_mean) / out_std;
}

torch::Tensor DynamicsEnsembleImpl::predict_members(const torch::Tensor& obs, const torch::Tensor& act) {
  const int64_t K = config_.members;
  auto in = normalize_input(obs, act);
  if (in.dim() == 2) in = in.unsqueeze(0).expand({K, -1, -1});
  const auto delta = torch::addcmul(out_mean, forward_normalized(in), out_std);
  return (obs.dim() == 2 ? obs.unsqueeze(0) : obs) + delta;
}

std::pair<torch::Tensor, torch::Tensor> DynamicsEnsembleImpl::predict_members_tangent(const torch::Tensor& obs,
                                                                                     const torch::Tensor& act,
                                                                                     const torch::Tensor& d_obs,
                                                                                     const torch::Tensor& d_act) {
  if (is_training()) throw Error("DynamicsEnsemble: the forward-mode pass needs evaluation mode");
  if (d_obs.sizes() != obs.sizes() || d_act.sizes() != act.sizes()) {
    throw Error("DynamicsEnsemble: tangents must have the shapes of obs and act");
  }
  const int64_t K = config_.members;
  auto h = normalize_input(obs, act);
  auto dh = torch::cat({d_obs, d_act}, -1) / data::input_scale(in_std);
  const auto tangent_next = [&](const torch::Tensor& delta, const torch::Tensor& d_delta) {
    const auto next = (obs.dim() == 2 ? obs.unsqueeze(0) : obs) + delta;
    return std::pair{next, d_delta + (d_obs.dim() == 2 ? d_obs.unsqueeze(0) : d_obs)};
  };
  if (h.device().is_cpu() && h.scalar_type() == torch::kFloat) {
    if (const auto layers = tangent_layers(); nn::ensemble_tangent_supported(layers, h, dh)) {
      const auto [y, dy] = nn::ensemble_tangent(layers, h, dh);
      return tangent_next(torch::addcmul(out_mean, y, out_std), dy * out_std);
    }
  }
  if (h.dim() == 2) h = h.unsqueeze(0).expand({K, -1, -1});
  for (size_t i = 0; i < hidden_.size(); ++i) {
    const auto& w = hidden_[i]->weight;
    h = nn::baddbmm(hidden_[i]->bias, h, w);
    dh = nn::bmm(dh.dim() == 2 ? dh.unsqueeze(0).expand({K, -1, -1}) : dh, w);
    if (config_.batch_norm) {
      const auto [scale, shift] = eval_batch_norm(i);
      h = torch::addcmul(shift, h, scale);
      dh = dh * scale;
    }
    h = torch::relu(h);
    dh = at::threshold_backward(dh, h, 0);
  }
  return tangent_next(torch::addcmul(out_mean, out_->forward(h), out_std), nn::bmm(dh, out_->weight) * out_std);
}

nn::EnsembleTangentLayers DynamicsEnsembleImpl::tangent_layers() const {
  nn::EnsembleTangentLayers layers;
  // The parameters as they are: a parameter that needs a gradient keeps the pass on the tensor ops.
  for (size_t i = 0; i < hidden_.size(); ++i) {
    layers.weight.push_back(hidden_[i]->weight);
    layers.bias.push_back(hidden_[i]->bias);
    if (config_.batch_norm) {
      const bool recorded =
          torch::GradMode::is_enabled() && (bn_gamma_[i].requires_grad() || bn_beta_[i].requires_grad());
      if (recorded) return {};
      torch::NoGradGuard no_grad;
      const auto [scale, shift] = eval_batch_norm(i);
      layers.scale.push_back(scale);
      layers.shift.push_back(shift);
    } else {
      layers.scale.push_back(torch::ones_like(hidden_[i]->bias));
      layers.shift.push_back(torch::zeros_like(hidden_[i]->bias));
    }
  }
  layers.weight.push_back(out_->weight);
  layers.bias.push_back(out_->bias);
  return layers;
}

torch::Tensor DynamicsEnsembleImpl::weights() const {
  return torch::softmax(logits_, 0);
}

torch::Tensor DynamicsEnsembleImpl::with_noise(const torch::Tensor& next) const {
  if (config_.noise <= 0.0) return next;
  return next + torch::randn_like(next) * (in_std.slice(0, 0, obs_dim_) * config_.noise);
}

torch::Tensor DynamicsEnsembleImpl::predict_mean(const torch::Tensor& obs, const torch::Tensor& act) {
  const auto members = predict_members(obs, act);
  return with_noise((members * weights().view({-1, 1, 1})).sum(0));
}

torch::Tensor DynamicsEnsembleImpl::sample_next(const torch::Tensor& obs, const torch::Tensor& act) {
  if (config_.sampling == "weighted_mean") return predict_mean(obs, act);
  const auto members = predict_members(obs, act);  // [K, B, n]
  const int64_t B = members.size(1);
  const auto pick = torch::randint(config_.members, {B}, torch::TensorOptions().dtype(torch::kLong).device(obs.device()));
  const auto rows = torch::arange(B, pick.options());
  return with_noise(members.index({pick, rows}));
}

torch::Tensor DynamicsEnsembleImpl::variance(const torch::Tensor& obs, const torch::Tensor& act) {
  return predict_members(obs, act).var(0, /*unbiased=*/false).mean(-1);
}

void DynamicsEnsembleImpl::fit_normalizers(const torch::Tensor& obs, const torch::Tensor& act,
                                           const torch::Tensor& next_obs) {
  if (obs.size(0) < 2) throw Error("DynamicsEnsemble: at least two transitions are needed to fit the normalisers");
  torch::NoGradGuard no_grad;
  data::RunningNormalizer input(in_mean.size(0), kMinStd), target(out_mean.size(0), kMinStd);
  input.fit(torch::cat({obs, act}, -1));
  target.fit(next_obs - obs);
  in_mean.copy_(input.mean());
  in_std.copy_(input.std());
  out_mean.copy_(target.mean());
  out_std.copy_(target.std());
}

std::pair<torch::Tensor, torch::Tensor> DynamicsEnsembleImpl::loss(const torch::Tensor& obs, const torch::Tensor& act,
                                                                   const torch::Tensor& next_obs) {
  const auto pred = forward_normalized(normalize_input(obs, act));
  const auto target = normalize_target(obs, next_obs);
  const auto member_mse = (pred - target).square().mean({1, 2});  // [K]
  auto total = member_mse.mean();
  if (config_.learn_weights) total = total + (weights() * member_mse.detach()).sum();
  return {total, member_mse.mean().detach()};
}

}  // namespace cdm::models
