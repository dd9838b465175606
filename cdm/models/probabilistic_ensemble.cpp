#include "cdm/models/probabilistic_ensemble.h"

#include <string>

#include <fmt/format.h>

#include "cdm/core/error.h"
#include "cdm/data/normalizer.h"
#include "cdm/nn/gemm.h"

namespace cdm::models {
namespace {
constexpr double kMinStd = 1e-6;
// normalize_input() centres a numerically constant input without scaling it (data::input_scale);
// in_std keeps its measured spread (the scale of the model noise, none in a constant input).
// Scaled by its tiny std, a model's small error in it was magnified a million times at the next
// step of a rollout (PETS's planned returns became NaN on Reacher).
constexpr double kInitMaxLogvar = 0.5;
constexpr double kInitMinLogvar = -10.0;
}  // namespace

void ProbabilisticEnsembleConfig::visit(config::Visitor& v) {
  v.field("members", members, "ensemble size K", config::closed(1, 64));
  v.field("elites", elites, "elite members E (lowest validation MSE) that make the predictions",
          config::closed(1, 64));
  v.field("hidden", hidden, "width of each hidden layer", config::closed(1, 8192));
  v.field("layers", layers, "number of hidden layers (SiLU)", config::closed(1, 16));
  v.field("propagation", propagation,
          "particles through the elites: a random elite per row and step (ts1), a fixed elite per particle "
          "(ts_inf), or the elites' mean without noise (expectation)",
          {"ts1", "ts_inf", "expectation"});
  v.field("logvar_bound_penalty", logvar_bound_penalty,
          "weight of Σ max_logvar − Σ min_logvar in the loss", config::closed(0, 10));
  v.field("noise", noise,
          "model-error study: N(0, (noise * state std)^2) added to every simulated next state (0 = none)",
          config::closed(0, 100));
  v.field("learn_logvar_bounds", learn_logvar_bounds,
          "learn the soft log-variance bounds (false: fixed at max 0.5, min −10)");
}

void validate_ensemble_config(const ProbabilisticEnsembleConfig& c, const std::string& section) {
  if (c.elites > c.members) {
    throw ConfigError(fmt::format("config key '{0}.elites' ({1}) exceeds '{0}.members' ({2})", section, c.elites,
                                  c.members));
  }
}

torch::Tensor gaussian_nll(const torch::Tensor& mean, const torch::Tensor& logvar, const torch::Tensor& target) {
  const auto per_entry = (mean - target).square() * torch::exp(-logvar) + logvar;
  return per_entry.mean({1, 2}).sum();
}

ProbabilisticEnsembleImpl::ProbabilisticEnsembleImpl(int64_t obs_dim, int64_t act_dim, bool learn_reward,
                                                     const ProbabilisticEnsembleConfig& c)
    : obs_dim_(obs_dim),
      act_dim_(act_dim),
      target_dim_(obs_dim + (learn_reward ? 1 : 0)),
      learn_reward_(learn_reward),
      config_(c) {
  if (obs_dim <= 0 || act_dim <= 0) throw Error("ProbabilisticEnsemble: obs_dim and act_dim must be positive");
  if (c.elites > c.members) {
    throw Error(fmt::format("ProbabilisticEnsemble: {} elites exceed {} members", c.elites, c.members));
  }
  const int64_t K = c.members, W = c.hidden;
  int64_t width = obs_dim + act_dim;
  for (int i = 0; i < c.layers; ++i) {
    hidden_.push_back(register_module("hidden" + std::to_string(i), nn::EnsembleLinear(K, width, W)));
    width = W;
  }
  out_ = register_module("out", nn::EnsembleLinear(K, width, 2 * target_dim_));
  max_logvar = register_parameter("max_logvar", torch::full({target_dim_}, kInitMaxLogvar), c.learn_logvar_bounds);
  min_logvar = register_parameter("min_logvar", torch::full({target_dim_}, kInitMinLogvar), c.learn_logvar_bounds);
  in_mean = register_buffer("in_mean", torch::zeros({obs_dim + act_dim}));
  in_std = register_buffer("in_std", torch::ones({obs_dim + act_dim}));
  elites_ = register_buffer("elites", torch::arange(int64_t{c.elites}, torch::kLong));
}

GaussianPrediction ProbabilisticEnsembleImpl::forward_normalized(const torch::Tensor& input,
                                                                 const torch::Tensor& members) {
  auto layer = [&members](nn::EnsembleLinear& l, const torch::Tensor& h) {
    if (!members.defined()) return l->forward(h);
    return nn::baddbmm(l->bias.index_select(0, members), h, l->weight.index_select(0, members));
  };
  auto h = input;
  for (auto& l : hidden_) h = torch::silu(layer(l, h));
  const auto out = layer(out_, h);
  const auto mean = out.narrow(-1, 0, target_dim_);
  auto logvar = out.narrow(-1, target_dim_, target_dim_);
  logvar = max_logvar - torch::nn::functional::softplus(max_logvar - logvar);
  logvar = min_logvar + torch::nn::functional::softplus(logvar - min_logvar);
  return {mean, logvar};
}

torch::Tensor ProbabilisticEnsembleImpl::normalize_input(const torch::Tensor& obs, const torch::Tensor& act) const {
  return (torch::cat({obs, act}, -1) - in_mean) / data::input_scale(in_std);
}

GaussianPrediction ProbabilisticEnsembleImpl::predict(const torch::Tensor& obs, const torch::Tensor& act,
                                                      const torch::Tensor& members) {
  auto in = normalize_input(obs, act);
  const int64_t E = members.defined() ? members.size(0) : config_.members;
  if (in.dim() == 2) in = in.unsqueeze(0).expand({E, -1, -1});
  return forward_normalized(in, members);
}

torch::Tensor ProbabilisticEnsembleImpl::targets(const torch::Tensor& obs, const torch::Tensor& next_obs,
                                                 const torch::Tensor& reward) const {
  const auto delta = next_obs - obs;
  if (!learn_reward_) return delta;
  if (!reward.defined()) throw Error("ProbabilisticEnsemble: the model learns the reward but none was given");
  return torch::cat({delta, reward.unsqueeze(-1).to(delta.dtype())}, -1);
}

torch::Tensor ProbabilisticEnsembleImpl::loss(const torch::Tensor& obs, const torch::Tensor& act,
                                              const torch::Tensor& next_obs, const torch::Tensor& reward) {
  const auto [mean, logvar] = forward_normalized(normalize_input(obs, act));
  auto total = gaussian_nll(mean, logvar, targets(obs, next_obs, reward));
  if (config_.logvar_bound_penalty > 0.0) {
    total = total + config_.logvar_bound_penalty * (max_logvar.sum() - min_logvar.sum());
  }
  return total;
}

torch::Tensor ProbabilisticEnsembleImpl::member_mse(const torch::Tensor& obs, const torch::Tensor& act,
                                                    const torch::Tensor& next_obs, const torch::Tensor& reward) {
  torch::NoGradGuard no_grad;
  const auto pred = predict(obs, act);
  auto target = targets(obs, next_obs, reward);
  if (target.dim() == 2) target = target.unsqueeze(0);
  return (pred.mean - target).square().mean({1, 2});
}

void ProbabilisticEnsembleImpl::fit_input_normalizer(const torch::Tensor& obs, const torch::Tensor& act) {
  if (obs.size(0) < 2) throw Error("ProbabilisticEnsemble: at least two transitions are needed to fit the normaliser");
  torch::NoGradGuard no_grad;
  data::RunningNormalizer input(in_mean.size(0), kMinStd);
  input.fit(torch::cat({obs, act}, -1));
  in_mean.copy_(input.mean());
  in_std.copy_(input.std());
}

void ProbabilisticEnsembleImpl::set_elites(const torch::Tensor& members) {
  if (members.dim() != 1 || members.size(0) != config_.elites) {
    throw Error(fmt::format("ProbabilisticEnsemble: {} elite indices expected", config_.elites));
  }
  const auto m = members.to(torch::kLong).cpu();
  if (m.min().item<int64_t>() < 0 || m.max().item<int64_t>() >= config_.members) {
    throw Error("ProbabilisticEnsemble: an elite index is not a member");
  }
  torch::NoGradGuard no_grad;
  elites_.copy_(m.to(elites_.device()));
}

Propagator::Mode Propagator::mode_of(const std::string& name) {
  if (name == "ts1") return Mode::ts1;
  if (name == "ts_inf") return Mode::ts_inf;
  if (name == "expectation") return Mode::expectation;
  throw ConfigError(fmt::format("unknown propagation '{}'; known: ts1, ts_inf, expectation", name));
}

Propagator::Propagator(ProbabilisticEnsemble model, Mode mode, int64_t particles)
    : model_(std::move(model)), mode_(mode), particles_(particles) {
  if (particles <= 0) throw Error("Propagator: the number of particles must be positive");
  if (mode_ == Mode::ts_inf) slots_ = draw_slots();
}

torch::Tensor Propagator::draw_slots() const {
  const auto E = model_->elites().size(0);
  const auto opts = torch::TensorOptions().dtype(torch::kLong).device(model_->elites().device());
  return torch::remainder(torch::randperm(particles_, opts), E);
}

ModelStep Propagator::step(const torch::Tensor& obs, const torch::Tensor& act) {
  if (obs.size(0) != particles_) {
    throw Error(fmt::format("Propagator: {} particles expected, got {} rows", particles_, obs.size(0)));
  }
  torch::NoGradGuard no_grad;
  const auto& elites = model_->elites();
  const int64_t E = elites.size(0), n = model_->obs_dim();
  torch::Tensor y;
  if (mode_ == Mode::expectation) {
    y = model_->predict(obs, act, elites).mean.mean(0);
    last_members_ = torch::Tensor();
  } else {
    const auto slots = mode_ == Mode::ts1 ? draw_slots() : slots_;
    // Group the rows by slot into one [E, R, ·] batch (R = the largest group), padded with zeros.
    const auto order = torch::argsort(slots);
    const auto sorted = slots.index_select(0, order);
    const auto counts = torch::bincount(sorted, {}, E);
    const auto starts = torch::cumsum(counts, 0) - counts;
    const auto position = torch::arange(particles_, slots.options()) - starts.index_select(0, sorted);
    const int64_t R = counts.max().item<int64_t>();
    const auto input = model_->normalize_input(obs, act).index_select(0, order);
    auto grouped = torch::zeros({E, R, input.size(1)}, input.options());
    grouped.index_put_({sorted, position}, input);
    const auto pred = model_->forward_normalized(grouped, elites);
    const auto mean = pred.mean.index({sorted, position});
    const auto std = torch::exp(0.5 * pred.logvar.index({sorted, position}));
    const auto sample = torch::addcmul(mean, std, torch::randn_like(mean));
    y = torch::empty_like(sample);
    y.index_copy_(0, order, sample);
    last_members_ = elites.index_select(0, slots);
  }
  ModelStep out;
  out.next_obs = obs + y.narrow(-1, 0, n);
  const double noise = model_->config().noise;
  if (noise > 0.0) {
    // Model-error study (paper Section 7.6): N(0, (noise·std_x)²) per state dimension, std_x of the
    // states the input normaliser was fitted to.
    out.next_obs = out.next_obs + torch::randn_like(out.next_obs) * (model_->in_std.slice(0, 0, n) * noise);
  }
  if (model_->learns_reward()) out.reward = y.select(-1, n);
  return out;
}

}  // namespace cdm::models
