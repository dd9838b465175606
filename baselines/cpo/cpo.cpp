#include "baselines/cpo/cpo.h"

#include <cmath>

#include <fmt/format.h>

#include "baselines/cpo/cpo_step.h"
#include "cdm/agents/gae.h"
#include "cdm/core/error.h"
#include "cdm/nn/gradients.h"
#include "cdm/nn/serialize.h"

namespace cdm::baselines {

void CpoConfig::visit(config::Visitor& v) {
  v.field("hidden_width", hidden_width, "units per hidden layer (tanh) of the policy and the value networks",
          config::closed(1, 65536));
  v.field("hidden_layers", hidden_layers, "hidden layers of the policy and the value networks", config::closed(1, 16));
  v.field("gamma", gamma, "discount factor of the reward", config::closed_open(0, 1));
  v.field("gae_lambda", gae_lambda, "GAE λ of the reward advantages", config::closed(0, 1));
  v.field("cost_gamma", cost_gamma, "discount factor of the cost advantages", config::closed_open(0, 1));
  v.field("cost_lambda", cost_lambda, "GAE λ of the cost advantages", config::closed(0, 1));
  v.field("cost_limit", cost_limit, "budget d of the expected cost per episode", config::at_least(0));
  v.field("max_kl", max_kl, "trust region δ: mean KL(old ‖ new) per update", config::positive());
  v.field("cg_iters", cg_iters, "conjugate-gradient iterations", config::closed(1, 1000));
  v.field("cg_damping", cg_damping, "damping added to the Fisher products", config::at_least(0));
  v.field("backtrack_iters", backtrack_iters, "line-search steps", config::closed(1, 100));
  v.field("backtrack_coef", backtrack_coef, "line-search shrink factor", config::open(0, 1));
  v.field("value_lr", value_lr, "Adam learning rate of the value networks", config::open_closed(0, 1));
  v.field("value_epochs", value_epochs, "passes over each rollout when fitting the value networks",
          config::closed(1, 1000));
  v.field("value_minibatches", value_minibatches, "minibatches per value pass", config::closed(1, 1 << 20));
  v.field("init_log_std", init_log_std, "initial log-std of the policy", config::closed(-20, 2));
}

void CpoSettings::visit(config::Visitor& v) {
  v.section("schedule", schedule, "on-policy rollouts and normalisation");
  v.section("cpo", cpo, "CPO learner");
}

namespace {

const agents::RunConfig& with_cost(const agents::RunConfig& c) {
  if (!c.env.cost) {
    throw ConfigError("config key 'env.cost': CPO needs the environment's constraint; set env.cost=true");
  }
  return c;
}

torch::Tensor flat(const std::vector<torch::Tensor>& ts) {
  std::vector<torch::Tensor> parts;
  for (const auto& t : ts) parts.push_back(t.reshape({-1}));
  return torch::cat(parts);
}

void set_flat(const std::vector<torch::Tensor>& params, const torch::Tensor& values) {
  torch::NoGradGuard no_grad;
  int64_t at = 0;
  for (const auto& p : params) {
    const int64_t n = p.numel();
    p.copy_(values.slice(0, at, at + n).view_as(p));
    at += n;
  }
}

}  // namespace

Cpo::Cpo(const agents::RunConfig& config, torch::Device device)
    : settings_(with_cost(config).settings<CpoSettings>()),
      device_(device),
      runner_(config, settings_.schedule, settings_.cpo.gamma, device) {
  const auto& spec = runner_.spec();
  const auto& c = settings_.cpo;
  const std::vector<int64_t> hidden(static_cast<size_t>(c.hidden_layers), c.hidden_width);
  models::DiagonalGaussianPolicyOptions po;
  po.obs_dim = spec.obs_dim;
  po.act_dim = spec.act_dim;
  po.hidden = hidden;
  po.init_log_std = c.init_log_std;
  policy_ = models::DiagonalGaussianPolicy(po);
  value_ = models::ValueNetwork(spec.obs_dim, hidden);
  cost_value_ = models::ValueNetwork(spec.obs_dim, hidden);
  policy_->to(device_);
  value_->to(device_);
  cost_value_->to(device_);
  policy_params_ = policy_->parameters();
  nn::AdamOptions adam;
  adam.lr = c.value_lr;
  value_opt_ = std::make_unique<nn::Adam>(value_->parameters(), adam);
  cost_value_opt_ = std::make_unique<nn::Adam>(cost_value_->parameters(), adam);
}

std::vector<std::string> Cpo::stat_columns() const {
  return {"value_loss", "cost_value_loss", "train_cost", "episode_cost", "step_case", "step_fraction", "kl", "entropy"};
}

double Cpo::fit_value(models::ValueNetwork& net, nn::Adam& opt, const torch::Tensor& obs, const torch::Tensor& targets) {
  const auto& c = settings_.cpo;
  const int64_t B = obs.size(0), mb = std::max<int64_t>(1, B / c.value_minibatches);
  const auto params = net->parameters();
  double last = 0.0;
  for (int e = 0; e < c.value_epochs; ++e) {
    const auto perm = torch::randperm(B, torch::TensorOptions().dtype(torch::kLong).device(device_));
    double sum = 0.0;
    int count = 0;
    for (int64_t start = 0; start + mb <= B; start += mb) {
      const auto idx = perm.slice(0, start, start + mb);
      const auto loss = (net->forward(obs.index_select(0, idx)) - targets.index_select(0, idx)).square().mean();
      nn::set_grads_to_none(params);
      loss.backward();
      opt.step();
      sum += loss.item<double>();
      ++count;
    }
    last = sum / count;
  }
  return last;
}

agents::IterationStats Cpo::iterate() {
  const auto& c = settings_.cpo;
  auto ro = runner_.collect([this](const torch::Tensor& obs) { return policy_->sample(obs); });
  const int64_t T = ro.rewards.size(0), N = ro.rewards.size(1), n = ro.obs.size(2), B = T * N;
  const auto obs = ro.obs.reshape({B, n}), next_obs = ro.next_obs.reshape({B, n});
  const auto act = ro.actions.reshape({B, -1});
  const auto old_logp = ro.log_probs.reshape({-1});
  torch::Tensor adv, cost_adv, returns, cost_returns;
  {
    torch::NoGradGuard no_grad;
    const auto v = value_->forward(obs).reshape({T, N}), nv = value_->forward(next_obs).reshape({T, N});
    const auto cv = cost_value_->forward(obs).reshape({T, N}), ncv = cost_value_->forward(next_obs).reshape({T, N});
    const auto a = agents::gae(ro.rewards, v, nv, ro.terminated, ro.episode_end, c.gamma, c.gae_lambda);
    const auto ac = agents::gae(ro.costs, cv, ncv, ro.terminated, ro.episode_end, c.cost_gamma, c.cost_lambda);
    returns = (a + v).reshape({-1});
    cost_returns = (ac + cv).reshape({-1});
    adv = a.reshape({-1});
    adv = (adv - adv.mean()) / (adv.std() + 1e-8);
    cost_adv = ac.reshape({-1});
    cost_adv = cost_adv - cost_adv.mean();
  }
  // J_C and the episode length H from the episodes this rollout finished (estimate_episode_cost).
  const auto episodes = runner_.take_train_episodes();
  episode_estimate_ = estimate_episode_cost(episodes.count, episodes.mean_cost, episodes.mean_length, episode_estimate_,
                                            ro.costs.mean().item<double>(), runner_.spec().max_episode_steps, T);
  const double horizon = episode_estimate_.length;
  const double c_violation = episode_estimate_.cost - c.cost_limit;

  // Old distribution, fixed.
  torch::Tensor old_mean, old_log_std;
  {
    torch::NoGradGuard no_grad;
    old_mean = policy_->mean(obs);
    old_log_std = policy_->log_std.clone();
  }
  auto surrogates = [&]() {
    const auto ratio = torch::exp(policy_->log_prob(obs, act) - old_logp);
    return std::make_pair((ratio * adv).mean(), horizon * (ratio * cost_adv).mean());
  };
  auto mean_kl = [&]() {
    return models::DiagonalGaussianPolicyImpl::kl(old_mean, old_log_std, policy_->mean(obs), policy_->log_std).mean();
  };

  auto [reward_sur, cost_sur] = surrogates();
  const auto g = flat(torch::autograd::grad({reward_sur}, policy_params_, {}, /*retain_graph=*/true));
  const auto b = flat(torch::autograd::grad({cost_sur}, policy_params_));
  const double reward_old = reward_sur.item<double>(), cost_old = cost_sur.item<double>();

  auto fisher = [&](const torch::Tensor& v) {
    const auto kl = mean_kl();
    const auto grads = flat(torch::autograd::grad({kl}, policy_params_, {}, /*retain_graph=*/true, /*create_graph=*/true));
    const auto hv = flat(torch::autograd::grad({grads.dot(v)}, policy_params_));
    return hv + c.cg_damping * v;
  };
  const auto Hinv_g = conjugate_gradient(fisher, g, c.cg_iters);
  const auto Hinv_b = conjugate_gradient(fisher, b, c.cg_iters);
  const double q = g.dot(Hinv_g).item<double>(), r = g.dot(Hinv_b).item<double>(), s = b.dot(Hinv_b).item<double>();
  runner_.check_finite("the reward gradient's H⁻¹-norm q", q);
  runner_.check_finite("the cost gradient's H⁻¹-norm s", s);
  const auto dir = cpo_direction(std::max(q, 0.0), r, std::max(s, 0.0), c_violation, c.max_kl);
  const auto step = Hinv_g * dir.alpha - Hinv_b * dir.beta;

  const auto theta_old = flat(policy_params_).detach().clone();
  double accepted = 0.0, kl_value = 0.0;
  double frac = 1.0;
  for (int j = 0; j < c.backtrack_iters; ++j, frac *= c.backtrack_coef) {
    set_flat(policy_params_, theta_old + step * frac);
    torch::NoGradGuard no_grad;
    const double kl = mean_kl().item<double>();
    const auto [rs, cs] = surrogates();
    const double reward_gain = rs.item<double>() - reward_old, cost_change = cs.item<double>() - cost_old;
    const bool ok = cpo_accepts_step(kl, c.max_kl, reward_gain, cost_change, c_violation);
    if (ok) {
      accepted = frac;
      kl_value = kl;
      break;
    }
  }
  if (accepted == 0.0) set_flat(policy_params_, theta_old);

  const double value_loss = fit_value(value_, *value_opt_, obs, returns);
  const double cost_value_loss = fit_value(cost_value_, *cost_value_opt_, obs, cost_returns);

  agents::IterationStats stats;
  stats.iteration = runner_.iteration() + 1;
  stats.train_return = episodes.mean_return;
  const double train_cost = episodes.mean_cost;
  runner_.check_finite("value_loss", value_loss);
  runner_.check_finite("cost_value_loss", cost_value_loss);
  runner_.check_parameters("policy", *policy_);
  runner_.check_parameters("value", *value_);
  runner_.check_parameters("cost_value", *cost_value_);
  stats.values = {{"value_loss", value_loss},
                  {"cost_value_loss", cost_value_loss},
                  {"train_cost", train_cost},
                {"episode_cost", episode_estimate_.cost},
                  {"step_case", static_cast<double>(static_cast<int>(dir.kind))},
                  {"step_fraction", accepted},
                  {"kl", kl_value},
                  {"entropy", policy_->entropy().item<double>()}};
  runner_.finish_iteration();
  stats.env_steps = runner_.env_steps();
  return stats;
}

agents::EvalResult Cpo::evaluate(int episodes, uint64_t seed) {
  return runner_.evaluate([this](const torch::Tensor& obs) { return policy_->mean(obs); }, episodes, seed);
}

std::string Cpo::fingerprint() const {
  const auto& spec = runner_.spec();
  return fmt::format("algo=cpo env={} obs={} act={} cpo={}x{}", spec.name, spec.obs_dim, spec.act_dim,
                     settings_.cpo.hidden_width, settings_.cpo.hidden_layers);
}

void Cpo::save(torch::serialize::OutputArchive& archive) const {
  torch::serialize::OutputArchive runner, vopt, copt;
  runner_.save(runner);
  value_opt_->save(vopt);
  cost_value_opt_->save(copt);
  archive.write("runner", runner);
  nn::write_module(archive, "policy", *policy_);
  nn::write_module(archive, "value", *value_);
  nn::write_module(archive, "cost_value", *cost_value_);
  archive.write("value_opt", vopt);
  archive.write("cost_value_opt", copt);
  archive.write("episode_estimate", torch::tensor({episode_estimate_.cost, episode_estimate_.length}, torch::kDouble));
}

void Cpo::load(torch::serialize::InputArchive& archive) {
  torch::serialize::InputArchive runner, vopt, copt;
  archive.read("runner", runner);
  archive.read("value_opt", vopt);
  archive.read("cost_value_opt", copt);
  const auto policy = nn::read_module(archive, "policy", *policy_);
  const auto value = nn::read_module(archive, "value", *value_);
  const auto cost_value = nn::read_module(archive, "cost_value", *cost_value_);
  auto vs = value_opt_->read(vopt, "value_opt");
  auto cs = cost_value_opt_->read(copt, "cost_value_opt");
  runner_.load(runner);
  nn::copy_into(policy, policy_params_);
  nn::copy_into(value, value_->parameters());
  nn::copy_into(cost_value, cost_value_->parameters());
  // Written since the estimate is kept; an older checkpoint starts without one.
  EpisodeCostEstimate estimate;
  torch::Tensor e;
  if (archive.try_read("episode_estimate", e)) {
    if (e.numel() != 2 || e.scalar_type() != torch::kDouble) throw Error("checkpoint: malformed CPO episode estimate");
    estimate = {e[0].item<double>(), e[1].item<double>()};
  }
  value_opt_->commit(std::move(vs));
  cost_value_opt_->commit(std::move(cs));
  episode_estimate_ = estimate;
}

}  // namespace cdm::baselines
