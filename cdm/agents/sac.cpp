#include "cdm/agents/sac.h"

#include <cmath>
#include <string>

#include <fmt/format.h>

#include "cdm/agents/sac_direct_gradients.h"
#include "cdm/core/error.h"
#include "cdm/core/shape.h"
#include "cdm/nn/gradients.h"
#include "cdm/nn/mlp.h"
#include "cdm/nn/serialize.h"

namespace cdm::agents {


void SacConfig::visit(config::Visitor& v) {
  v.field("hidden_width", hidden_width, "units per hidden layer of the policy and of each critic",
          config::closed(1, 65536));
  v.field("hidden_layers", hidden_layers, "hidden layers of the policy and of each critic", config::closed(1, 16));
  v.field("lr", lr, "Adam learning rate of the actor, the critics and the temperature", config::open_closed(0, 1));
  v.field("gamma", gamma, "discount factor", config::closed_open(0, 1));
  v.field("tau", tau, "Polyak factor of the target critics per update", config::closed(0, 1));
  v.field("batch_size", batch_size, "transitions per update", config::closed(1, 1 << 24));
  v.field("init_alpha", init_alpha, "initial entropy temperature alpha", config::positive());
  v.field("learn_alpha", learn_alpha, "tune alpha towards the target entropy");
  v.field("target_entropy_auto", target_entropy_auto, "use the target entropy -dim(u)");
  v.field("target_entropy", target_entropy, "target entropy (nats) when target_entropy_auto is false",
          config::closed(-1e6, 1e6));
  v.field("grad_clip", grad_clip, "max global gradient norm per network; 0 disables clipping", config::at_least(0));
  v.field("log_std_min", log_std_min, "lower clamp of the policy's log standard deviation", config::closed(-100, 100));
  v.field("log_std_max", log_std_max, "upper clamp of the policy's log standard deviation", config::closed(-100, 100));
  v.field("direct_gradients", direct_gradients,
          "compute the SAC losses' gradients without autograd on float32 CPU networks (an extra policy loss "
          "such as CDM's stability term still by autograd); the same values up to float rounding");
}

void SacConfig::validate() const {
  if (!(log_std_min < log_std_max)) {
    throw ConfigError(fmt::format("config keys 'sac.log_std_min' ({}) and 'sac.log_std_max' ({}): the minimum must "
                                  "be below the maximum",
                                  log_std_min, log_std_max));
  }
}


SacLearner::SacLearner(int64_t obs_dim, int64_t act_dim, const std::vector<double>& act_low,
                       const std::vector<double>& act_high, const SacConfig& config, torch::Device device)
    : obs_dim_(obs_dim), act_dim_(act_dim), config_(config), device_(device) {
  if (obs_dim <= 0 || act_dim <= 0) {
    throw Error(fmt::format("SacLearner: obs_dim ({}) and act_dim ({}) must be positive", obs_dim, act_dim));
  }
  config_.validate();
  if (config_.hidden_width <= 0 || config_.hidden_layers <= 0) {
    throw Error("SacLearner: hidden_width and hidden_layers must be positive");
  }
  target_entropy_ = config_.target_entropy_auto ? -static_cast<double>(act_dim) : config_.target_entropy;
  const std::vector<int64_t> hidden(static_cast<size_t>(config_.hidden_layers), config_.hidden_width);

  models::GaussianPolicyOptions po;
  po.obs_dim = obs_dim;
  po.act_dim = act_dim;
  po.hidden = hidden;
  po.log_std_min = config_.log_std_min;
  po.log_std_max = config_.log_std_max;
  po.act_low = act_low;
  po.act_high = act_high;
  policy_ = models::GaussianPolicy(po);

  models::TwinQOptions qo;
  qo.obs_dim = obs_dim;
  qo.act_dim = act_dim;
  qo.hidden = hidden;
  critic_ = models::TwinQ(qo);
  target_critic_ = models::TwinQ(qo);
  nn::copy_parameters(*critic_, *target_critic_);

  policy_->to(device_);
  critic_->to(device_);
  target_critic_->to(device_);
  for (auto& p : target_critic_->parameters()) p.set_requires_grad(false);
  log_alpha_ = torch::full({1}, std::log(config_.init_alpha), torch::TensorOptions().device(device_))
                   .set_requires_grad(true);

  policy_params_ = policy_->parameters();
  critic_params_ = critic_->parameters();
  target_params_ = target_critic_->parameters();
  nn::AdamOptions adam;
  adam.lr = config_.lr;
  actor_opt_ = std::make_unique<nn::Adam>(policy_params_, adam);
  critic_opt_ = std::make_unique<nn::Adam>(critic_params_, adam);
  alpha_opt_ = std::make_unique<nn::Adam>(std::vector<torch::Tensor>{log_alpha_}, adam);
  if (config_.direct_gradients && SacDirectGradients::supports(policy_, critic_, target_critic_)) {
    direct_ = std::make_unique<SacDirectGradients>(policy_, critic_, target_critic_);
  }
}

SacLearner::~SacLearner() = default;
SacLearner::SacLearner(SacLearner&&) noexcept = default;
SacLearner& SacLearner::operator=(SacLearner&&) noexcept = default;

double SacLearner::alpha() const { return std::exp(log_alpha_.item<double>()); }

void SacLearner::check_batch(const data::Batch& b) const {
  const int64_t n = b.obs.defined() && b.obs.dim() == 2 ? b.obs.size(0) : -1;
  auto ok = [&](const torch::Tensor& t, int64_t width) {
    if (!t.defined() || t.device() != device_ || t.scalar_type() != torch::kFloat) return false;
    if (width == 0) return t.dim() == 1 && t.size(0) == n;
    return t.dim() == 2 && t.size(0) == n && t.size(1) == width;
  };
  if (n <= 0 || !ok(b.obs, obs_dim_) || !ok(b.act, act_dim_) || !ok(b.reward, 0) || !ok(b.next_obs, obs_dim_) ||
      !ok(b.terminated, 0)) {
    throw Error(fmt::format(
        "SacLearner::update: expected float32 tensors on {} shaped obs [B, {}], act [B, {}], reward [B], "
        "next_obs [B, {}], terminated [B] with B > 0; got {}, {}, {}, {}, {}",
        device_.str(), obs_dim_, act_dim_, obs_dim_, shape_of(b.obs), shape_of(b.act), shape_of(b.reward),
        shape_of(b.next_obs), shape_of(b.terminated)));
  }
}

SacStats SacLearner::update(const data::Batch& b, const ExtraPolicyLoss& extra_policy_loss) {
  check_batch(b);
  SacStats stats;
  const auto alpha = log_alpha_.detach().exp();  // [1]
  stats.alpha = alpha.squeeze();

  const bool direct = direct_ && direct_->bind();
  const auto scalar = [this](double v) { return torch::full({}, v, torch::TensorOptions().device(device_)); };

  // Critic: y = r + γ(1 − d)(min_i Q̄_i(s', a') − α log π(a'|s')), a' ~ π(·|s').
  if (direct) {
    stats.q_loss = scalar(direct_->critic(b, alpha.item<float>(), static_cast<float>(config_.gamma)));
  } else {
    torch::Tensor target;
    {
      torch::NoGradGuard no_grad;
      auto next = policy_->sample(b.next_obs);
      auto soft_value = target_critic_->min_q(b.next_obs, next.action).sub_(next.log_prob.mul_(alpha));
      target = torch::addcmul(b.reward, 1.0 - b.terminated, soft_value, config_.gamma);
    }
    const auto q = critic_->forward(b.obs, b.act);  // [2, B]
    const auto q_loss = (q - target).square().mean() * 2.0;
    nn::set_grads_to_none(critic_params_);
    q_loss.backward();
    stats.q_loss = q_loss.detach();
  }
  nn::clip_grad_norm(critic_params_, config_.grad_clip);
  critic_opt_->step();

  // Actor: E[α log π(a|s) − min_i Q_i(s, a)] (+ extra), a ~ π(·|s) reparameterised. Gradients are
  // taken with respect to the policy parameters only, so no critic (or other module reached by the
  // extra loss) computes weight gradients.
  torch::Tensor log_prob_mean;
  auto check_extra = [](const torch::Tensor& extra) {
    if (!extra.defined() || extra.numel() != 1) {
      throw Error("SacLearner::update: the extra policy loss must return a scalar tensor");
    }
  };
  if (direct) {
    const auto r = direct_->actor(b, alpha.item<float>());
    stats.policy_loss = scalar(r.policy_loss);
    log_prob_mean = scalar(r.log_prob_mean);
    stats.extra_loss = scalar(0.0);
    if (extra_policy_loss) {
      // The extra loss's gradient by autograd, added to the direct one.
      const auto extra = extra_policy_loss(policy_, b.obs);
      check_extra(extra);
      // An extra loss that does not depend on the policy (CDM's open-loop contraction term) adds no
      // gradient.
      if (extra.requires_grad()) {
        const auto grads = torch::autograd::grad({extra.reshape({})}, policy_params_, /*grad_outputs=*/{},
                                                 /*retain_graph=*/false, /*create_graph=*/false, /*allow_unused=*/true);
        for (size_t i = 0; i < policy_params_.size(); ++i) {
          if (grads[i].defined()) policy_params_[i].mutable_grad().add_(grads[i]);
        }
      }
      stats.extra_loss = extra.detach().reshape({});
    }
  } else {
    auto sample = policy_->sample(b.obs);
    const auto q_pi = critic_->min_q(b.obs, sample.action);
    const auto policy_loss = (alpha * sample.log_prob - q_pi).mean();
    auto actor_loss = policy_loss;
    if (extra_policy_loss) {
      const auto extra = extra_policy_loss(policy_, b.obs);
      check_extra(extra);
      actor_loss = policy_loss + extra.reshape({});
      stats.extra_loss = extra.detach().reshape({});
    } else {
      stats.extra_loss = scalar(0.0);
    }
    auto grads = torch::autograd::grad({actor_loss}, policy_params_, /*grad_outputs=*/{}, /*retain_graph=*/false,
                                       /*create_graph=*/false, /*allow_unused=*/true);
    for (size_t i = 0; i < policy_params_.size(); ++i) policy_params_[i].mutable_grad() = std::move(grads[i]);
    stats.policy_loss = policy_loss.detach();
    log_prob_mean = sample.log_prob.detach().mean();
  }
  nn::clip_grad_norm(policy_params_, config_.grad_clip);
  actor_opt_->step();

  // Temperature: J(log α) = −log α·(E[log π] + H̄), whose gradient is −(E[log π] + H̄).
  stats.entropy = -log_prob_mean;
  if (config_.learn_alpha) {
    log_alpha_.mutable_grad() = (-(log_prob_mean + target_entropy_)).reshape({1});
    alpha_opt_->step();
  }

  nn::polyak_update(*critic_, *target_critic_, config_.tau);
  ++updates_;
  return stats;
}

torch::Tensor SacLearner::act(const torch::Tensor& obs, bool deterministic) {
  torch::NoGradGuard no_grad;
  return deterministic ? policy_->mean_action(obs) : policy_->sample(obs).action;
}

void SacLearner::act(const double* obs, double* action, bool deterministic) {
  policy_->act_into(obs, action, deterministic);
}

std::vector<double> SacLearner::act(const std::vector<double>& obs, bool deterministic) {
  if (static_cast<int64_t>(obs.size()) != obs_dim_) {
    throw Error(fmt::format("SacLearner::act: observation has {} values, expected {}", obs.size(), obs_dim_));
  }
  std::vector<double> action(static_cast<size_t>(act_dim_));
  act(obs.data(), action.data(), deterministic);
  return action;
}


void SacLearner::save(torch::serialize::OutputArchive& archive) const {
  archive.write("obs_dim", c10::IValue(obs_dim_));
  archive.write("act_dim", c10::IValue(act_dim_));
  archive.write("hidden_width", c10::IValue(static_cast<int64_t>(config_.hidden_width)));
  archive.write("hidden_layers", c10::IValue(static_cast<int64_t>(config_.hidden_layers)));
  archive.write("updates", c10::IValue(updates_));
  nn::write_module(archive, "policy", *policy_);
  nn::write_module(archive, "critic", *critic_);
  nn::write_module(archive, "target_critic", *target_critic_);
  archive.write("log_alpha", log_alpha_.detach());
  torch::serialize::OutputArchive actor_opt, critic_opt, alpha_opt;
  actor_opt_->save(actor_opt);
  critic_opt_->save(critic_opt);
  alpha_opt_->save(alpha_opt);
  archive.write("actor_opt", actor_opt);
  archive.write("critic_opt", critic_opt);
  archive.write("alpha_opt", alpha_opt);
}

void SacLearner::load(torch::serialize::InputArchive& archive) {
  c10::IValue obs_dim, act_dim, width, layers, updates;
  if (!archive.try_read("obs_dim", obs_dim) || !archive.try_read("act_dim", act_dim) ||
      !archive.try_read("hidden_width", width) || !archive.try_read("hidden_layers", layers) ||
      !archive.try_read("updates", updates) || !obs_dim.isInt() || !act_dim.isInt() || !width.isInt() ||
      !layers.isInt() || !updates.isInt()) {
    throw Error("SacLearner::load: the archive holds no SAC learner (missing or mistyped entries)");
  }
  if (obs_dim.toInt() != obs_dim_ || act_dim.toInt() != act_dim_ || width.toInt() != config_.hidden_width ||
      layers.toInt() != config_.hidden_layers) {
    throw Error(fmt::format(
        "SacLearner::load: the archive holds a learner with obs_dim {}, act_dim {}, {} hidden layers of {}; this "
        "learner has obs_dim {}, act_dim {}, {} hidden layers of {}",
        obs_dim.toInt(), act_dim.toInt(), layers.toInt(), width.toInt(), obs_dim_, act_dim_, config_.hidden_layers,
        config_.hidden_width));
  }
  std::vector<torch::Tensor> policy_values, critic_values, target_values;
  try {
    policy_values = nn::read_module(archive, "policy", *policy_);
    critic_values = nn::read_module(archive, "critic", *critic_);
    target_values = nn::read_module(archive, "target_critic", *target_critic_);
  } catch (const Error& e) {
    throw Error(fmt::format("SacLearner::load: {}", e.what()));
  }
  torch::Tensor log_alpha;
  if (!archive.try_read("log_alpha", log_alpha) || log_alpha.sizes() != log_alpha_.sizes()) {
    throw Error("SacLearner::load: missing or malformed 'log_alpha'");
  }
  torch::serialize::InputArchive actor_ar, critic_ar, alpha_ar;
  if (!archive.try_read("actor_opt", actor_ar) || !archive.try_read("critic_opt", critic_ar) ||
      !archive.try_read("alpha_opt", alpha_ar)) {
    throw Error("SacLearner::load: the archive lacks optimiser states");
  }
  nn::Adam::State actor_state, critic_state, alpha_state;
  try {
    actor_state = actor_opt_->read(actor_ar, "actor_opt");
    critic_state = critic_opt_->read(critic_ar, "critic_opt");
    alpha_state = alpha_opt_->read(alpha_ar, "alpha_opt");
  } catch (const Error& e) {
    throw Error(fmt::format("SacLearner::load: {}", e.what()));
  }
  nn::copy_into(policy_values, policy_params_);
  nn::copy_into(critic_values, critic_params_);
  nn::copy_into(target_values, target_params_);
  {
    torch::NoGradGuard no_grad;
    log_alpha_.copy_(log_alpha);
  }
  actor_opt_->commit(std::move(actor_state));
  critic_opt_->commit(std::move(critic_state));
  alpha_opt_->commit(std::move(alpha_state));
  updates_ = updates.toInt();
}

}  // namespace cdm::agents
