#include "baselines/td3/td3_learner.h"

#include <fmt/format.h>

#include "cdm/core/error.h"
#include "cdm/nn/gradients.h"
#include "cdm/nn/mlp.h"
#include "cdm/nn/serialize.h"

namespace cdm::baselines {

void Td3Config::visit(config::Visitor& v) {
  v.field("hidden_width", hidden_width, "units per hidden layer of the actor and of each critic",
          config::closed(1, 65536));
  v.field("hidden_layers", hidden_layers, "hidden layers of the actor and of each critic", config::closed(1, 16));
  v.field("lr", lr, "Adam learning rate of the actor and the critics", config::open_closed(0, 1));
  v.field("gamma", gamma, "discount factor", config::closed_open(0, 1));
  v.field("tau", tau, "Polyak factor of the target actor and critics per actor step", config::closed(0, 1));
  v.field("batch_size", batch_size, "transitions per update", config::closed(1, 1 << 24));
  v.field("exploration_noise", exploration_noise,
          "std of the Gaussian exploration noise, as a fraction of the action half-width", config::at_least(0));
  v.field("policy_noise", policy_noise, "std of the target-smoothing noise (fraction of the half-width)",
          config::at_least(0));
  v.field("noise_clip", noise_clip, "clip of the target-smoothing noise (fraction of the half-width)",
          config::at_least(0));
  v.field("policy_delay", policy_delay, "critic updates per actor and target update", config::closed(1, 1000));
}

namespace {

std::vector<double> or_ones(const std::vector<double>& v, int64_t m, double sign) {
  return v.empty() ? std::vector<double>(static_cast<size_t>(m), sign) : v;
}

}  // namespace

DeterministicActorImpl::DeterministicActorImpl(int64_t obs_dim, int64_t act_dim, const std::vector<int64_t>& hidden,
                                               const std::vector<double>& act_low,
                                               const std::vector<double>& act_high) {
  const auto low = or_ones(act_low, act_dim, -1.0), high = or_ones(act_high, act_dim, 1.0);
  if (static_cast<int64_t>(low.size()) != act_dim || static_cast<int64_t>(high.size()) != act_dim) {
    throw Error(fmt::format("DeterministicActor: action bounds must have {} values", act_dim));
  }
  auto lo = torch::tensor(low, torch::kDouble), hi = torch::tensor(high, torch::kDouble);
  scale = register_buffer("scale", ((hi - lo) * 0.5).to(torch::kFloat));
  center = register_buffer("center", ((hi + lo) * 0.5).to(torch::kFloat));
  net_ = register_module("net", nn::make_mlp({obs_dim, hidden, act_dim}));
}

torch::Tensor DeterministicActorImpl::forward(const torch::Tensor& obs) {
  return torch::addcmul(center, scale, torch::tanh(net_->forward(obs)));
}

torch::Tensor smoothing_noise(const torch::Tensor& like, double sigma, double clip) {
  return (torch::randn_like(like) * sigma).clamp_(-clip, clip);
}

Td3Learner::Td3Learner(int64_t obs_dim, int64_t act_dim, const std::vector<double>& act_low,
                       const std::vector<double>& act_high, const Td3Config& config, torch::Device device)
    : obs_dim_(obs_dim), act_dim_(act_dim), config_(config), device_(device) {
  if (obs_dim <= 0 || act_dim <= 0) {
    throw Error(fmt::format("Td3Learner: obs_dim ({}) and act_dim ({}) must be positive", obs_dim, act_dim));
  }
  const std::vector<int64_t> hidden(static_cast<size_t>(config_.hidden_layers), config_.hidden_width);
  actor_ = DeterministicActor(obs_dim, act_dim, hidden, act_low, act_high);
  target_actor_ = DeterministicActor(obs_dim, act_dim, hidden, act_low, act_high);
  nn::copy_parameters(*actor_, *target_actor_);
  models::TwinQOptions qo;
  qo.obs_dim = obs_dim;
  qo.act_dim = act_dim;
  qo.hidden = hidden;
  critic_ = models::TwinQ(qo);
  target_critic_ = models::TwinQ(qo);
  nn::copy_parameters(*critic_, *target_critic_);
  for (auto* m : std::initializer_list<torch::nn::Module*>{actor_.get(), target_actor_.get(), critic_.get(),
                                                           target_critic_.get()}) {
    m->to(device_);
  }
  for (auto& p : target_actor_->parameters()) p.set_requires_grad(false);
  for (auto& p : target_critic_->parameters()) p.set_requires_grad(false);
  actor_params_ = actor_->parameters();
  critic_params_ = critic_->parameters();
  target_actor_params_ = target_actor_->parameters();
  target_critic_params_ = target_critic_->parameters();
  nn::AdamOptions adam;
  adam.lr = config_.lr;
  actor_opt_ = std::make_unique<nn::Adam>(actor_params_, adam);
  critic_opt_ = std::make_unique<nn::Adam>(critic_params_, adam);
  low_ = actor_->center - actor_->scale;
  high_ = actor_->center + actor_->scale;
}

Td3Learner::~Td3Learner() = default;

torch::Tensor Td3Learner::target_actions(const torch::Tensor& next_obs) {
  torch::NoGradGuard no_grad;
  const auto mu = target_actor_->forward(next_obs);
  const auto noise = smoothing_noise(mu, config_.policy_noise, config_.noise_clip) * actor_->scale;
  return torch::max(torch::min(mu + noise, high_), low_);
}

Td3Stats Td3Learner::update(const data::Batch& b) {
  if (b.size() <= 0 || b.obs.size(1) != obs_dim_ || b.act.size(1) != act_dim_) {
    throw Error(fmt::format("Td3Learner::update: expected a batch of obs [B, {}] and act [B, {}]", obs_dim_, act_dim_));
  }
  Td3Stats stats;
  torch::Tensor target;
  {
    torch::NoGradGuard no_grad;
    const auto next_q = target_critic_->min_q(b.next_obs, target_actions(b.next_obs));
    target = torch::addcmul(b.reward, 1.0 - b.terminated, next_q, config_.gamma);
  }
  const auto q = critic_->forward(b.obs, b.act);  // [2, B]
  const auto q_loss = (q - target).square().mean() * 2.0;
  nn::set_grads_to_none(critic_params_);
  q_loss.backward();
  critic_opt_->step();
  stats.q_loss = q_loss.detach();
  ++updates_;
  if (updates_ % config_.policy_delay == 0) {
    // −Q1(s, μ(s)); the gradient reaches the actor's parameters only.
    const auto q1 = critic_->forward(b.obs, actor_->forward(b.obs)).select(0, 0);
    const auto policy_loss = -q1.mean();
    auto grads = torch::autograd::grad({policy_loss}, actor_params_);
    for (size_t i = 0; i < actor_params_.size(); ++i) actor_params_[i].mutable_grad() = std::move(grads[i]);
    actor_opt_->step();
    nn::polyak_update(*critic_, *target_critic_, config_.tau);
    nn::polyak_update(*actor_, *target_actor_, config_.tau);
    stats.policy_loss = policy_loss.detach();
    stats.actor_stepped = true;
  } else {
    stats.policy_loss = torch::full({}, std::nan(""), torch::TensorOptions().device(device_));
  }
  return stats;
}

torch::Tensor Td3Learner::act(const torch::Tensor& obs) {
  torch::NoGradGuard no_grad;
  return actor_->forward(obs);
}

void Td3Learner::act(const double* obs, double* action) {
  torch::NoGradGuard no_grad;
  const auto o = torch::from_blob(const_cast<double*>(obs), {1, obs_dim_}, torch::kDouble)
                     .to(torch::TensorOptions().dtype(torch::kFloat).device(device_));
  const auto a = actor_->forward(o).to(torch::kCPU, torch::kDouble).contiguous();
  std::copy_n(a.data_ptr<double>(), act_dim_, action);
}

void Td3Learner::save(torch::serialize::OutputArchive& archive) const {
  archive.write("sizes", torch::tensor({obs_dim_, act_dim_, static_cast<int64_t>(config_.hidden_width),
                                        static_cast<int64_t>(config_.hidden_layers), updates_}));
  nn::write_module(archive, "actor", *actor_);
  nn::write_module(archive, "target_actor", *target_actor_);
  nn::write_module(archive, "critic", *critic_);
  nn::write_module(archive, "target_critic", *target_critic_);
  torch::serialize::OutputArchive actor_opt, critic_opt;
  actor_opt_->save(actor_opt);
  critic_opt_->save(critic_opt);
  archive.write("actor_opt", actor_opt);
  archive.write("critic_opt", critic_opt);
}

void Td3Learner::load(torch::serialize::InputArchive& archive) {
  torch::Tensor sizes;
  if (!archive.try_read("sizes", sizes) || sizes.numel() != 5 || sizes.scalar_type() != torch::kLong) {
    throw Error("Td3Learner::load: the archive holds no TD3 learner");
  }
  if (sizes[0].item<int64_t>() != obs_dim_ || sizes[1].item<int64_t>() != act_dim_ ||
      sizes[2].item<int64_t>() != config_.hidden_width || sizes[3].item<int64_t>() != config_.hidden_layers) {
    throw Error(fmt::format("Td3Learner::load: the archive holds a learner of other sizes ({})",
                            fmt::join(sizes.data_ptr<int64_t>(), sizes.data_ptr<int64_t>() + 4, ", ")));
  }
  std::vector<torch::Tensor> actor, target_actor, critic, target_critic;
  nn::Adam::State actor_state, critic_state;
  try {
    actor = nn::read_module(archive, "actor", *actor_);
    target_actor = nn::read_module(archive, "target_actor", *target_actor_);
    critic = nn::read_module(archive, "critic", *critic_);
    target_critic = nn::read_module(archive, "target_critic", *target_critic_);
    torch::serialize::InputArchive actor_ar, critic_ar;
    if (!archive.try_read("actor_opt", actor_ar) || !archive.try_read("critic_opt", critic_ar)) {
      throw Error("the archive lacks optimiser states");
    }
    actor_state = actor_opt_->read(actor_ar, "actor_opt");
    critic_state = critic_opt_->read(critic_ar, "critic_opt");
  } catch (const Error& e) {
    throw Error(fmt::format("Td3Learner::load: {}", e.what()));
  }
  nn::copy_into(actor, actor_params_);
  nn::copy_into(target_actor, target_actor_params_);
  nn::copy_into(critic, critic_params_);
  nn::copy_into(target_critic, target_critic_params_);
  actor_opt_->commit(std::move(actor_state));
  critic_opt_->commit(std::move(critic_state));
  updates_ = sizes[4].item<int64_t>();
}

}  // namespace cdm::baselines
