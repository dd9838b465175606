#include "cdm/agents/agent.h"

#include <cmath>
#include <cstring>
#include <filesystem>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "cdm/contraction/losses.h"
#include "cdm/core/error.h"
#include "cdm/nn/mlp.h"
#include "envs/registry.h"

namespace cdm::agents {
namespace {

constexpr uint64_t kStreamEnv = 1, kStreamAgent = 2;

double mean_or_nan(double sum, int count) { return count > 0 ? sum / count : std::nan(""); }

torch::Tensor rng_to_tensor(const Rng::State& s) {
  auto t = torch::zeros({6}, torch::kLong);
  for (int i = 0; i < 4; ++i) t[i] = static_cast<int64_t>(s.s[static_cast<size_t>(i)]);
  t[4] = s.has_spare ? 1 : 0;
  int64_t bits = 0;
  std::memcpy(&bits, &s.spare, sizeof bits);
  t[5] = bits;
  return t;
}

Rng::State rng_from_tensor(const torch::Tensor& t) {
  if (t.numel() != 6) throw Error("checkpoint: malformed random-generator state");
  Rng::State s;
  for (int i = 0; i < 4; ++i) s.s[static_cast<size_t>(i)] = static_cast<uint64_t>(t[i].item<int64_t>());
  s.has_spare = t[4].item<int64_t>() != 0;
  const int64_t bits = t[5].item<int64_t>();
  std::memcpy(&s.spare, &bits, sizeof bits);
  return s;
}

}  // namespace

Agent::Agent(const TrainConfig& config, torch::Device device)
    : config_(config), device_(device), stability_(config.stability), rng_(derive_seed(config.seed, kStreamAgent)) {
  seed_torch(static_cast<uint64_t>(config_.seed));
  env_ = envs::make_env(config_.env);
  env_->seed(derive_seed(config_.seed, kStreamEnv));
  const auto& spec = env_->spec();
  sac_ = std::make_unique<SacLearner>(spec.obs_dim, spec.act_dim, spec.act_low, spec.act_high, config_.sac, device_);
  if (model_based()) {
    model_ = models::DynamicsEnsemble(spec.obs_dim, spec.act_dim, config_.model);
    model_->to(device_);
    model_trainer_ = std::make_unique<models::EnsembleTrainer>(model_, config_.model_optim);
    metric_ = models::ContractionMetric(spec.obs_dim, config_.metric);
    metric_->to(device_);
    metric_learner_ = std::make_unique<contraction::MetricLearner>(metric_, config_.metric_optim, config_.contraction,
                                                                   config_.displacement);
    const auto& s = config_.schedule;
    const int64_t cap = std::max<int64_t>(1, int64_t{s.rollout_batch} * s.rollout_horizon * s.model_retain_iterations);
    rollouts_ = std::make_unique<data::ReplayBuffer>(spec.obs_dim, spec.act_dim, cap);
  }
  real_ = std::make_unique<data::ReplayBuffer>(spec.obs_dim, spec.act_dim,
                                               std::min(config_.schedule.replay_capacity, config_.steps));
  obs_.resize(static_cast<size_t>(spec.obs_dim));
  next_obs_.resize(obs_.size());
  action_.resize(static_cast<size_t>(spec.act_dim));
  env_->reset_into(obs_.data());
}

bool Agent::stability_enabled() const {
  return model_based() && stability_.value() > 0.0 && model_trainings_ > 0;
}

void Agent::collect_step(double& return_sum, int& episodes) {
  const auto& spec = env_->spec();
  if (env_steps_ < config_.schedule.warmup_steps) {
    for (int j = 0; j < spec.act_dim; ++j) action_[j] = rng_.uniform(spec.act_low[j], spec.act_high[j]);
  } else {
    sac_->act(obs_.data(), action_.data(), /*deterministic=*/false);
  }
  const auto info = env_->step_into(action_.data(), next_obs_.data());
  real_->add(obs_.data(), action_.data(), info.reward, next_obs_.data(), info.terminated);
  episode_return_ += info.reward;
  ++env_steps_;
  if (info.terminated || info.truncated) {
    return_sum += episode_return_;
    ++episodes;
    episode_return_ = 0.0;
    env_->reset_into(obs_.data());
  } else {
    obs_.swap(next_obs_);
  }
}

Agent::ClosedLoop Agent::closed_loop(models::GaussianPolicy& policy) {
  ClosedLoop c;
  c.f = [this](const torch::Tensor& x, const torch::Tensor& u) { return model_->predict_members(x, u); };
  c.pi = [&policy](const torch::Tensor& x) { return policy->mean_action(x); };
  c.tangents.f = [this](const torch::Tensor& x, const torch::Tensor& u, const torch::Tensor& dx,
                        const torch::Tensor& du) { return model_->predict_members_tangent(x, u, dx, du); };
  c.tangents.controller = [&policy](const torch::Tensor& x, const torch::Tensor& dx) {
    return policy->mean_action_tangent(x, dx);
  };
  return c;
}

void Agent::sac_update(IterationStats& stats, int& count) {
  const int64_t B = config_.sac.batch_size;
  data::Batch batch;
  if (model_based() && rollouts_->size() > 0) {
    const auto n_real = static_cast<int64_t>(std::llround(config_.schedule.real_ratio * static_cast<double>(B)));
    if (n_real >= B) {
      batch = real_->sample(B, rng_, device_);
    } else if (n_real <= 0) {
      batch = rollouts_->sample(B, rng_, device_);
    } else {
      batch = data::Batch::cat(real_->sample(n_real, rng_, device_), rollouts_->sample(B - n_real, rng_, device_));
    }
  } else {
    batch = real_->sample(B, rng_, device_);
  }
  ExtraPolicyLoss extra;
  if (stability_enabled() && sac_->updates() % config_.schedule.stability_every == 0) {
    const double weight = stability_.value();
    const double beta = contraction::annealed_beta(config_.contraction, metric_learner_->updates());
    const int64_t m = std::min<int64_t>(config_.schedule.stability_batch, batch.size());
    const auto act = batch.act.slice(0, 0, m);
    extra = [this, weight, beta, m, act](models::GaussianPolicy& policy, const torch::Tensor& obs) {
      // The term trains the policy only: no gradient into the model.
      nn::FrozenParameters frozen(*model_);
      const auto [f, pi, tangents] = closed_loop(policy);
      return weight * contraction::policy_stability_term(metric_, f, pi, obs.slice(0, 0, m), act, config_.displacement,
                                                         config_.contraction, beta, tangents);
    };
  }
  const auto s = sac_->update(batch, extra);
  stats.q_loss += s.q_loss.item<double>();
  stats.policy_loss += s.policy_loss.item<double>();
  stats.stability_loss += s.extra_loss.item<double>();
  ++count;
}

void Agent::train_model(IterationStats& stats) {
  const auto all = real_->stored();
  model_->fit_normalizers(all.obs.to(device_), all.act.to(device_), all.next_obs.to(device_));
  {
    torch::NoGradGuard no_grad;
    const auto n = env_->spec().obs_dim;
    metric_->set_input_normalization(model_->in_mean.slice(0, 0, n), model_->in_std.slice(0, 0, n));
  }
  double sum = 0.0;
  const int updates = config_.schedule.model_updates;
  for (int i = 0; i < updates; ++i) {
    const auto b = real_->sample_bootstrap(config_.model.members, config_.schedule.batch_size, rng_, device_);
    sum += model_trainer_->step(b.obs, b.act, b.next_obs);
  }
  model_->eval();
  stats.dynamics_loss = mean_or_nan(sum, updates);
  if (updates > 0) check_finite("dynamics_loss", stats.dynamics_loss);
  ++model_trainings_;
}

void Agent::train_metric(IterationStats& stats) {
  const auto [f, pi, tangents] = closed_loop(sac_->policy());
  double sum = 0.0;
  const int updates = config_.schedule.metric_updates;
  for (int i = 0; i < updates; ++i) {
    const auto b = real_->sample(config_.schedule.batch_size, rng_, device_);
    const auto s = metric_learner_->update(f, pi, b.obs, b.act, tangents);
    sum += s.loss;
    stats.contraction_rate = s.diagnostics.contraction_rate;
    stats.energy_ratio = s.diagnostics.energy_ratio;
  }
  stats.metric_loss = mean_or_nan(sum, updates);
  if (updates > 0) check_finite("metric_loss", stats.metric_loss);
}

void Agent::refresh_rollouts() {
  const auto& s = config_.schedule;
  if (s.rollout_batch <= 0 || real_->empty()) return;
  torch::NoGradGuard no_grad;
  auto state = real_->sample(s.rollout_batch, rng_, device_).obs;
  for (int h = 0; h < s.rollout_horizon && state.size(0) > 0; ++h) {
    const auto act = sac_->act(state, /*deterministic=*/false);
    const auto next = model_->sample_next(state, act);
    const auto reward = env_->reward(state, act, next);
    const auto done = env_->terminated(next);
    rollouts_->add_batch(state, act, reward, next, done);
    state = next.index({done.logical_not()});
  }
}

IterationStats Agent::iterate() {
  IterationStats stats;
  stats.iteration = iteration_ + 1;
  stats.beta_stab = model_based() ? stability_.value() : 0.0;
  const auto& s = config_.schedule;
  const int64_t ready_at = std::max<int64_t>({s.warmup_steps, config_.sac.batch_size, s.batch_size});
  double return_sum = 0.0;
  int episodes = 0, sac_count = 0;
  for (int64_t i = 0; i < s.iteration_steps && env_steps_ < config_.steps; ++i) {
    collect_step(return_sum, episodes);
    if (env_steps_ >= ready_at) {
      for (int u = 0; u < s.updates_per_step; ++u) sac_update(stats, sac_count);
    }
  }
  stats.dynamics_loss = stats.metric_loss = stats.contraction_rate = stats.energy_ratio = std::nan("");
  stats.metric_condition = std::nan("");
  if (env_steps_ >= ready_at) {
    if (model_based()) {
      if (s.model_updates > 0 || model_trainings_ == 0) train_model(stats);
      if (s.metric_updates > 0 && !config_.metric.fixed_identity) train_metric(stats);
      refresh_rollouts();
      const auto states = real_->sample(std::min<int64_t>(256, real_->size()), rng_, device_).obs;
      stats.metric_condition = metric_->spectrum(states).condition.mean().item<double>();
    }
    for (int u = 0; u < s.policy_updates; ++u) sac_update(stats, sac_count);
  }
  stats.q_loss = mean_or_nan(stats.q_loss, sac_count);
  stats.policy_loss = mean_or_nan(stats.policy_loss, sac_count);
  stats.stability_loss = mean_or_nan(stats.stability_loss, sac_count);
  stats.train_return = mean_or_nan(return_sum, episodes);
  stats.entropy_alpha = sac_->alpha();
  if (sac_count > 0) {
    check_finite("q_loss", stats.q_loss);
    check_finite("policy_loss", stats.policy_loss);
    check_finite("stability_loss", stats.stability_loss);
  }
  check_parameters();
  ++iteration_;
  stats.env_steps = env_steps_;
  return stats;
}

EvalResult Agent::evaluate(int episodes, uint64_t seed) {
  auto env = envs::make_env(config_.env);
  env->seed(seed);
  const auto& spec = env->spec();
  std::vector<double> obs(static_cast<size_t>(spec.obs_dim)), act(static_cast<size_t>(spec.act_dim));
  EvalResult r;
  for (int e = 0; e < episodes; ++e) {
    env->reset_into(obs.data());
    double total = 0.0;
    for (;;) {
      sac_->act(obs.data(), act.data(), /*deterministic=*/true);
      const auto info = env->step_into(act.data(), obs.data());
      total += info.reward;
      if (info.terminated || info.truncated) break;
    }
    r.returns.push_back(total);
  }
  double sum = 0.0, sq = 0.0;
  for (double x : r.returns) sum += x;
  r.mean = sum / episodes;
  for (double x : r.returns) sq += (x - r.mean) * (x - r.mean);
  r.std = std::sqrt(sq / episodes);
  return r;
}

void Agent::check_finite(const char* what, double value) const {
  if (!std::isfinite(value)) {
    throw DivergenceError(fmt::format("{} is not finite ({}) at iteration {}", what, value, iteration_ + 1));
  }
}

void Agent::check_parameters() const {
  auto check = [this](const char* owner, const torch::nn::Module& m) {
    for (const auto& p : m.named_parameters()) {
      if (!torch::isfinite(p.value()).all().item<bool>()) {
        throw DivergenceError(
            fmt::format("parameter {}.{} is not finite at iteration {}", owner, p.key(), iteration_ + 1));
      }
    }
  };
  check("policy", *sac_->policy());
  check("critic", *sac_->critic());
  if (model_based()) {
    check("model", *model_);
    check("metric", *metric_);
  }
}

std::string Agent::fingerprint() const {
  const auto& spec = env_->spec();
  return fmt::format("env={} obs={} act={} algo={} sac={}x{} model={}x{}x{} bn={} metric={}x{}", spec.name,
                     spec.obs_dim, spec.act_dim, config_.algo, config_.sac.hidden_width, config_.sac.hidden_layers,
                     config_.model.members, config_.model.hidden, config_.model.layers, config_.model.batch_norm,
                     config_.metric.hidden, config_.metric.layers);
}

void Agent::save(const std::string& path) const {
  torch::serialize::OutputArchive ar;
  ar.write("fingerprint", c10::IValue(fingerprint()));
  ar.write("counters", torch::tensor({env_steps_, iteration_, model_trainings_,
                                      model_based() ? metric_learner_->updates() : int64_t{0}}));
  const auto st = stability_.state();
  ar.write("stability", torch::tensor({st.value, st.last_return, st.has_return ? 1.0 : 0.0}, torch::kDouble));
  ar.write("rng", rng_to_tensor(rng_.state()));
  ar.write("torch_rng", at::detail::getDefaultCPUGenerator().get_state());
  torch::serialize::OutputArchive sac, real;
  sac_->save(sac);
  ar.write("sac", sac);
  real_->save(real);
  ar.write("replay", real);
  if (model_based()) {
    torch::serialize::OutputArchive model, model_opt, metric, metric_opt, rollouts;
    model_->save(model);
    model_trainer_->optimizer().save(model_opt);
    metric_->save(metric);
    metric_learner_->optimizer().save(metric_opt);
    rollouts_->save(rollouts);
    ar.write("model", model);
    ar.write("model_optim", model_opt);
    ar.write("metric", metric);
    ar.write("metric_optim", metric_opt);
    ar.write("rollouts", rollouts);
  }
  const std::string tmp = path + ".tmp";
  try {
    ar.save_to(tmp);
  } catch (const c10::Error& e) {
    throw Error(fmt::format("cannot write checkpoint '{}': {}", tmp, e.what_without_backtrace()));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw Error(fmt::format("cannot move checkpoint '{}' to '{}': {}", tmp, path, ec.message()));
}

void Agent::load(const std::string& path) {
  if (!std::filesystem::exists(path)) throw InputError(fmt::format("checkpoint '{}' does not exist", path));
  torch::serialize::InputArchive ar;
  try {
    ar.load_from(path);
  } catch (const c10::Error& e) {
    throw InputError(fmt::format("checkpoint '{}' is corrupt or not a CDM checkpoint: {}", path,
                                 e.what_without_backtrace()));
  }
  try {
    c10::IValue fp;
    ar.read("fingerprint", fp);
    if (!fp.isString() || fp.toStringRef() != fingerprint()) {
      throw InputError(fmt::format("checkpoint '{}' does not match this run: it holds [{}], the run is [{}]", path,
                                   fp.isString() ? fp.toStringRef() : std::string("?"), fingerprint()));
    }
    torch::Tensor counters, stab, rng, torch_rng;
    ar.read("counters", counters);
    ar.read("stability", stab);
    ar.read("rng", rng);
    ar.read("torch_rng", torch_rng);
    torch::serialize::InputArchive sac, real;
    ar.read("sac", sac);
    ar.read("replay", real);
    sac_->load(sac);
    real_->load(real);
    if (model_based()) {
      torch::serialize::InputArchive model, model_opt, metric, metric_opt, rollouts;
      ar.read("model", model);
      ar.read("model_optim", model_opt);
      ar.read("metric", metric);
      ar.read("metric_optim", metric_opt);
      ar.read("rollouts", rollouts);
      model_->load(model);
      model_trainer_->optimizer().load(model_opt);
      metric_->load(metric);
      metric_learner_->optimizer().load(metric_opt);
      rollouts_->load(rollouts);
      metric_learner_->set_updates(counters[3].item<int64_t>());
      model_->eval();
    }
    env_steps_ = counters[0].item<int64_t>();
    iteration_ = counters[1].item<int64_t>();
    model_trainings_ = counters[2].item<int64_t>();
    stability_.set_state({stab[0].item<double>(), stab[1].item<double>(), stab[2].item<double>() != 0.0});
    rng_.set_state(rng_from_tensor(rng));
    auto gen = at::detail::getDefaultCPUGenerator();
    gen.set_state(torch_rng);
  } catch (const c10::Error& e) {
    throw InputError(fmt::format("checkpoint '{}' is incomplete or corrupt: {}", path, e.what_without_backtrace()));
  }
  // The episode in progress at the checkpoint is not stored: collection restarts with a new episode.
  episode_return_ = 0.0;
  env_->reset_into(obs_.data());
}

}  // namespace cdm::agents
