#include "baselines/ppo/ppo.h"

#include <cmath>

#include <fmt/format.h>

#include "cdm/agents/gae.h"
#include "cdm/core/random.h"
#include "cdm/nn/gradients.h"
#include "cdm/nn/serialize.h"

namespace cdm::baselines {

void PpoConfig::visit(config::Visitor& v) {
  v.field("hidden_width", hidden_width, "units per hidden layer (tanh) of the policy and of the value network",
          config::closed(1, 65536));
  v.field("hidden_layers", hidden_layers, "hidden layers of the policy and of the value network",
          config::closed(1, 16));
  v.field("lr", lr, "Adam learning rate", config::open_closed(0, 1));
  v.field("anneal_lr", anneal_lr, "decay the learning rate linearly to 0 over the run");
  v.field("gamma", gamma, "discount factor", config::closed_open(0, 1));
  v.field("gae_lambda", gae_lambda, "GAE λ", config::closed(0, 1));
  v.field("clip", clip, "clip range ε of the probability ratio", config::open(0, 1));
  v.field("epochs", epochs, "passes over each rollout", config::closed(1, 1000));
  v.field("minibatches", minibatches, "minibatches per pass", config::closed(1, 1 << 20));
  v.field("entropy_coef", entropy_coef, "weight of the entropy bonus", config::at_least(0));
  v.field("value_coef", value_coef, "weight of the value loss", config::at_least(0));
  v.field("max_grad_norm", max_grad_norm, "global gradient-norm clip; 0 disables it", config::at_least(0));
  v.field("init_log_std", init_log_std, "initial log-std of the policy", config::closed(-20, 2));
  v.field("target_kl", target_kl, "stop an update's passes once the approximate KL exceeds it; 0 never stops",
          config::at_least(0));
}

void PpoSettings::visit(config::Visitor& v) {
  v.section("schedule", schedule, "on-policy rollouts and normalisation");
  v.section("ppo", ppo, "PPO learner");
}

torch::Tensor ppo_clip_loss(const torch::Tensor& log_prob, const torch::Tensor& old_log_prob,
                            const torch::Tensor& advantages, double clip) {
  const auto ratio = torch::exp(log_prob - old_log_prob);
  const auto unclipped = ratio * advantages;
  const auto clipped = torch::clamp(ratio, 1.0 - clip, 1.0 + clip) * advantages;
  return -torch::min(unclipped, clipped).mean();
}

Ppo::Ppo(const agents::RunConfig& config, torch::Device device)
    : settings_(config.settings<PpoSettings>()),
      device_(device),
      runner_(config, settings_.schedule, settings_.ppo.gamma, device) {
  const auto& spec = runner_.spec();
  const auto& c = settings_.ppo;
  const std::vector<int64_t> hidden(static_cast<size_t>(c.hidden_layers), c.hidden_width);
  models::DiagonalGaussianPolicyOptions po;
  po.obs_dim = spec.obs_dim;
  po.act_dim = spec.act_dim;
  po.hidden = hidden;
  po.init_log_std = c.init_log_std;
  policy_ = models::DiagonalGaussianPolicy(po);
  value_ = models::ValueNetwork(spec.obs_dim, hidden);
  policy_->to(device_);
  value_->to(device_);
  params_ = policy_->parameters();
  for (const auto& p : value_->parameters()) params_.push_back(p);
  nn::AdamOptions adam;
  adam.lr = c.lr;
  adam.eps = 1e-5;
  opt_ = std::make_unique<nn::Adam>(params_, adam);
  const int64_t per_iteration = settings_.schedule.rollout_steps;
  total_iterations_ = std::max<int64_t>(1, (config.steps + per_iteration - 1) / per_iteration);
}

std::vector<std::string> Ppo::stat_columns() const {
  return {"policy_loss", "value_loss", "entropy", "approx_kl", "clip_fraction", "explained_variance", "train_cost"};
}

agents::IterationStats Ppo::iterate() {
  const auto& c = settings_.ppo;
  auto rollout = runner_.collect([this](const torch::Tensor& obs) { return policy_->sample(obs); });
  const int64_t T = rollout.rewards.size(0), N = rollout.rewards.size(1), n = rollout.obs.size(2);
  torch::Tensor values, next_values;
  {
    torch::NoGradGuard no_grad;
    values = value_->forward(rollout.obs.reshape({T * N, n})).reshape({T, N});
    next_values = value_->forward(rollout.next_obs.reshape({T * N, n})).reshape({T, N});
  }
  const auto adv = agents::gae(rollout.rewards, values, next_values, rollout.terminated, rollout.episode_end, c.gamma,
                               c.gae_lambda);
  const auto returns = (adv + values).reshape({-1});
  const auto obs = rollout.obs.reshape({T * N, n});
  const auto act = rollout.actions.reshape({T * N, -1});
  const auto old_logp = rollout.log_probs.reshape({-1});
  const auto flat_adv = adv.reshape({-1});
  const int64_t B = T * N;
  const int64_t mb = std::max<int64_t>(1, B / c.minibatches);

  if (c.anneal_lr) {
    const double frac = 1.0 - static_cast<double>(runner_.iteration()) / static_cast<double>(total_iterations_);
    opt_->set_lr(c.lr * std::max(frac, 0.0));
  }
  double policy_loss_sum = 0.0, value_loss_sum = 0.0, kl_sum = 0.0, clip_sum = 0.0;
  int count = 0;
  bool stop = false;
  for (int e = 0; e < c.epochs && !stop; ++e) {
    const auto perm = torch::randperm(B, torch::TensorOptions().dtype(torch::kLong).device(device_));
    for (int64_t start = 0; start + mb <= B; start += mb) {
      const auto idx = perm.slice(0, start, start + mb);
      const auto o = obs.index_select(0, idx);
      auto a_adv = flat_adv.index_select(0, idx);
      if (mb > 1) a_adv = (a_adv - a_adv.mean()) / (a_adv.std() + 1e-8);
      const auto logp = policy_->log_prob(o, act.index_select(0, idx));
      const auto old = old_logp.index_select(0, idx);
      const auto pg = ppo_clip_loss(logp, old, a_adv, c.clip);
      const auto v_loss = 0.5 * (value_->forward(o) - returns.index_select(0, idx)).square().mean();
      const auto loss = pg + c.value_coef * v_loss - c.entropy_coef * policy_->entropy();
      nn::set_grads_to_none(params_);
      loss.backward();
      nn::clip_grad_norm(params_, c.max_grad_norm);
      opt_->step();
      {
        torch::NoGradGuard no_grad;
        const auto log_ratio = logp.detach() - old;
        // The low-variance estimator E[(ρ − 1) − log ρ] of KL(old ‖ new).
        const double kl = ((log_ratio.exp() - 1.0) - log_ratio).mean().item<double>();
        kl_sum += kl;
        clip_sum += ((log_ratio.exp() - 1.0).abs() > c.clip).to(torch::kFloat).mean().item<double>();
        policy_loss_sum += pg.item<double>();
        value_loss_sum += v_loss.item<double>();
        ++count;
        if (c.target_kl > 0 && kl > c.target_kl) {
          stop = true;
          break;
        }
      }
    }
  }
  double explained = std::nan("");
  {
    const double var_ret = returns.var().item<double>();
    if (var_ret > 0) explained = 1.0 - (returns - values.reshape({-1})).var().item<double>() / var_ret;
  }
  agents::IterationStats stats;
  stats.iteration = runner_.iteration() + 1;
  const auto episodes = runner_.take_train_episodes();
  stats.train_return = episodes.mean_return;
  const double train_cost = episodes.mean_cost;
  const double policy_loss = policy_loss_sum / count, value_loss = value_loss_sum / count;
  runner_.check_finite("policy_loss", policy_loss);
  runner_.check_finite("value_loss", value_loss);
  runner_.check_parameters("policy", *policy_);
  runner_.check_parameters("value", *value_);
  stats.values = {{"policy_loss", policy_loss},
                  {"value_loss", value_loss},
                  {"entropy", policy_->entropy().item<double>()},
                  {"approx_kl", kl_sum / count},
                  {"clip_fraction", clip_sum / count},
                  {"explained_variance", explained},
                  {"train_cost", train_cost}};
  runner_.finish_iteration();
  stats.env_steps = runner_.env_steps();
  return stats;
}

agents::EvalResult Ppo::evaluate(int episodes, uint64_t seed) {
  return runner_.evaluate([this](const torch::Tensor& obs) { return policy_->mean(obs); }, episodes, seed);
}

std::string Ppo::fingerprint() const {
  const auto& spec = runner_.spec();
  return fmt::format("algo=ppo env={} obs={} act={} ppo={}x{}", spec.name, spec.obs_dim, spec.act_dim,
                     settings_.ppo.hidden_width, settings_.ppo.hidden_layers);
}

void Ppo::save(torch::serialize::OutputArchive& archive) const {
  torch::serialize::OutputArchive runner, opt;
  runner_.save(runner);
  opt_->save(opt);
  archive.write("runner", runner);
  nn::write_module(archive, "policy", *policy_);
  nn::write_module(archive, "value", *value_);
  archive.write("opt", opt);
}

void Ppo::load(torch::serialize::InputArchive& archive) {
  torch::serialize::InputArchive runner, opt;
  archive.read("runner", runner);
  archive.read("opt", opt);
  const auto policy = nn::read_module(archive, "policy", *policy_);
  const auto value = nn::read_module(archive, "value", *value_);
  auto state = opt_->read(opt, "opt");
  runner_.load(runner);
  nn::copy_into(policy, policy_->parameters());
  nn::copy_into(value, value_->parameters());
  opt_->commit(std::move(state));
}

}  // namespace cdm::baselines
