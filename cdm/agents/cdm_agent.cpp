#include "cdm/agents/cdm_agent.h"

#include <cmath>

#include <fmt/format.h>

#include "cdm/agents/sac_agent.h"
#include "cdm/nn/mlp.h"

namespace cdm::agents {
namespace {

double mean_or_nan(double sum, int count) { return count > 0 ? sum / count : std::nan(""); }

int64_t rollout_capacity(const CdmSchedule& s) {
  return std::max<int64_t>(1, int64_t{s.rollout_batch} * s.rollout_horizon * s.model_retain_iterations);
}

}  // namespace

void CdmSchedule::visit(config::Visitor& v) {
  OffPolicySchedule::visit(v);
  v.field("model_updates", model_updates, "ensemble gradient steps per iteration", config::closed(0, 1000000));
  v.field("metric_updates", metric_updates, "metric gradient steps per iteration", config::closed(0, 1000000));
  v.field("batch_size", batch_size, "minibatch size of the ensemble and metric updates", config::closed(2, 1 << 20));
  v.field("rollout_batch", rollout_batch, "start states of the model rollouts per iteration",
          config::closed(0, 10000000));
  v.field("rollout_horizon", rollout_horizon, "steps H of each model rollout", config::closed(1, 1000));
  v.field("model_retain_iterations", model_retain_iterations, "iterations of model rollouts kept",
          config::closed(1, 1000));
  v.field("real_ratio", real_ratio, "fraction of real transitions in each SAC batch", config::closed(0, 1));
  v.field("stability_batch", stability_batch, "states per evaluation of the policy's stability term",
          config::closed(1, 1 << 20));
  v.field("stability_every", stability_every,
          "the policy's stability term joins every k-th SAC update (1 = every update)", config::closed(1, 1000000));
}

CdmSettings::CdmSettings() {
  // Appendix C.2: learning rate 1e-3 and gradient-norm clip 1.0 for every network.
  sac.lr = 1e-3;
  sac.grad_clip = 1.0;
}

void CdmSettings::visit(config::Visitor& v) {
  v.section("schedule", schedule, "data collection and update schedule");
  v.section("sac", sac, "SAC learner of the policy and critics");
  v.section("model", model, "dynamics ensemble");
  v.section("model_optim", model_optim, "optimiser of the dynamics ensemble");
  v.section("metric", metric, "contraction metric");
  v.section("metric_optim", metric_optim, "optimiser of the contraction metric");
  v.section("contraction", contraction, "contraction loss");
  v.section("displacement", displacement, "virtual displacements");
  v.section("stability", stability, "stability term of the policy and its adaptive weight");
}

void CdmSettings::validate() const {
  if (schedule.real_ratio < 1.0 && schedule.rollout_batch == 0) {
    throw ConfigError("schedule.rollout_batch is 0 but schedule.real_ratio < 1 asks for model rollouts");
  }
}

CdmAgent::CdmAgent(const RunConfig& config, torch::Device device)
    : settings_(config.settings<CdmSettings>()),
      device_(device),
      runner_(config, settings_.schedule),
      stability_(settings_.stability),
      rollouts_(runner_.spec().obs_dim, runner_.spec().act_dim, rollout_capacity(settings_.schedule)) {
  const auto& spec = runner_.spec();
  sac_ = std::make_unique<SacLearner>(spec.obs_dim, spec.act_dim, spec.act_low, spec.act_high, settings_.sac, device_);
  model_ = models::DynamicsEnsemble(spec.obs_dim, spec.act_dim, settings_.model);
  model_->to(device_);
  model_trainer_ = std::make_unique<models::EnsembleTrainer>(model_, settings_.model_optim);
  metric_ = models::ContractionMetric(spec.obs_dim, settings_.metric);
  metric_->to(device_);
  metric_learner_ = std::make_unique<contraction::MetricLearner>(metric_, settings_.metric_optim,
                                                                 settings_.contraction, settings_.displacement);
}

std::vector<std::string> CdmAgent::stat_columns() const {
  return {"dynamics_loss", "metric_loss",      "contraction_rate",  "energy_ratio",      "policy_loss",
          "q_loss",        "entropy_alpha",    "beta_stab",         "metric_condition",  "metric_lambda_min",
          "metric_lambda_max", "stability_loss"};
}

void CdmAgent::after_evaluation(const EvalResult& result) {
  // Warm-up evaluations (random actions, no model yet) say nothing about the term's effect.
  if (stability_enabled()) stability_.update(result.mean);
}

ClosedLoopView CdmAgent::closed_loop_view() {
  ClosedLoopView v;
  auto& policy = sac_->policy();
  v.policy = [&policy](const torch::Tensor& x) { return policy->mean_action(x); };
  v.policy_tangent = [&policy](const torch::Tensor& x, const torch::Tensor& dx) {
    return policy->mean_action_tangent(x, dx);
  };
  const auto weights = [this] { return model_->weights(); };
  v.model = contraction::combined_dynamics(
      [this](const torch::Tensor& x, const torch::Tensor& u) { return model_->predict_members(x, u); }, weights);
  v.model_tangent = contraction::combined_tangent(
      [this](const torch::Tensor& x, const torch::Tensor& u, const torch::Tensor& dx, const torch::Tensor& du) {
        return model_->predict_members_tangent(x, u, dx, du);
      },
      weights);
  v.metric = [this](const torch::Tensor& x) { return metric_->forward(x); };
  v.alpha = settings_.contraction.alpha;
  v.states = runner_.replay().stored().obs;
  return v;
}

bool CdmAgent::stability_enabled() const { return stability_.value() > 0.0 && model_trainings_ > 0; }

CdmAgent::ClosedLoop CdmAgent::closed_loop(models::GaussianPolicy& policy) {
  ClosedLoop c;
  c.f = [this](const torch::Tensor& x, const torch::Tensor& u) { return model_->predict_members(x, u); };
  c.pi = [&policy](const torch::Tensor& x) { return policy->mean_action(x); };
  c.tangents.f = [this](const torch::Tensor& x, const torch::Tensor& u, const torch::Tensor& dx,
                        const torch::Tensor& du) { return model_->predict_members_tangent(x, u, dx, du); };
  c.tangents.controller = [&policy](const torch::Tensor& x, const torch::Tensor& dx) {
    return policy->mean_action_tangent(x, dx);
  };
  if (settings_.displacement.reduce == "weighted") {
    const auto weights = [this] { return model_->weights(); };
    c.f = contraction::combined_dynamics(std::move(c.f), weights);
    c.tangents.f = contraction::combined_tangent(std::move(c.tangents.f), weights);
  }
  return c;
}

void CdmAgent::sac_update(Stats& stats) {
  const auto& s = settings_.schedule;
  const auto batch =
      rollouts_.mixed_batch(runner_.replay(), settings_.sac.batch_size, s.real_ratio, runner_.rng(), device_);
  ExtraPolicyLoss extra;
  const bool joins = stability_enabled() && sac_->updates() % s.stability_every == 0;
  if (joins) {
    const double weight = stability_.value();
    stats.beta_stab = weight;
    const double beta = contraction::annealed_beta(settings_.contraction, metric_learner_->updates());
    const int64_t m = std::min<int64_t>(s.stability_batch, batch.size());
    const auto act = batch.act.slice(0, 0, m);
    extra = [this, weight, beta, m, act](models::GaussianPolicy& policy, const torch::Tensor& obs) {
      // The term trains the policy only: no gradient into the model.
      nn::FrozenParameters frozen(*model_);
      const auto [f, pi, tangents] = closed_loop(policy);
      return weight * contraction::policy_stability_term(metric_, f, pi, obs.slice(0, 0, m), act,
                                                         settings_.displacement, settings_.contraction, beta,
                                                         tangents);
    };
  }
  const auto r = sac_->update(batch, extra);
  stats.q_loss += r.q_loss.item<double>();
  stats.policy_loss += r.policy_loss.item<double>();
  if (joins) {
    stats.stability_loss += r.extra_loss.item<double>();
    ++stats.stability_updates;
  }
  ++stats.sac_updates;
}

void CdmAgent::train_model(Stats& stats) {
  const auto& real = runner_.replay();
  const auto all = real.stored();
  model_->fit_normalizers(all.obs.to(device_), all.act.to(device_), all.next_obs.to(device_));
  {
    torch::NoGradGuard no_grad;
    const auto n = runner_.spec().obs_dim;
    metric_->set_input_normalization(model_->in_mean.slice(0, 0, n), model_->in_std.slice(0, 0, n));
  }
  double sum = 0.0;
  const int updates = settings_.schedule.model_updates;
  for (int i = 0; i < updates; ++i) {
    const auto b =
        real.sample_bootstrap(settings_.model.members, settings_.schedule.batch_size, runner_.rng(), device_);
    sum += model_trainer_->step(b.obs, b.act, b.next_obs);
  }
  model_->eval();
  stats.dynamics_loss = mean_or_nan(sum, updates);
  if (updates > 0) runner_.check_finite("dynamics_loss", stats.dynamics_loss);
  ++model_trainings_;
}

void CdmAgent::train_metric(Stats& stats) {
  const auto [f, pi, tangents] = closed_loop(sac_->policy());
  double sum = 0.0;
  const int updates = settings_.schedule.metric_updates;
  for (int i = 0; i < updates; ++i) {
    const auto b = runner_.replay().sample(settings_.schedule.batch_size, runner_.rng(), device_);
    const auto s = metric_learner_->update(f, pi, b.obs, b.act, tangents);
    sum += s.loss;
    stats.contraction_rate = s.diagnostics.contraction_rate;
    stats.energy_ratio = s.diagnostics.energy_ratio;
  }
  stats.metric_loss = mean_or_nan(sum, updates);
  if (updates > 0) runner_.check_finite("metric_loss", stats.metric_loss);
}

void CdmAgent::refresh_rollouts() {
  const auto& s = settings_.schedule;
  const auto& env = runner_.env();
  rollouts_.refresh(
      runner_.replay(), s.rollout_batch, s.rollout_horizon,
      [this](const torch::Tensor& obs) { return sac_->act(obs, /*deterministic=*/false); },
      [this](const torch::Tensor& obs, const torch::Tensor& act) { return model_->sample_next(obs, act); },
      [&env](const torch::Tensor& o, const torch::Tensor& a, const torch::Tensor& n) { return env.reward(o, a, n); },
      [&env](const torch::Tensor& n) { return env.terminated(n); }, runner_.rng(), device_);
}

IterationStats CdmAgent::iterate() {
  const auto& s = settings_.schedule;
  const double nan = std::nan("");
  Stats stats{nan, nan, nan, nan, nan, nan, nan};
  const int64_t ready_at = runner_.ready_at(std::max<int64_t>(settings_.sac.batch_size, s.batch_size));
  runner_.collect_iteration(acting(*sac_, false), ready_at, [&] {
    for (int u = 0; u < s.updates_per_step; ++u) sac_update(stats);
  });
  if (runner_.env_steps() >= ready_at) {
    if (s.model_updates > 0 || model_trainings_ == 0) train_model(stats);
    if (s.metric_updates > 0 && !settings_.metric.fixed_identity) train_metric(stats);
    refresh_rollouts();
    const auto& real = runner_.replay();
    const auto states = real.sample(std::min<int64_t>(256, real.size()), runner_.rng(), device_).obs;
    const auto spectrum = metric_->spectrum(states);
    stats.metric_condition = spectrum.condition.mean().item<double>();
    stats.metric_lambda_min = spectrum.lambda_min.min().item<double>();
    stats.metric_lambda_max = spectrum.lambda_max.max().item<double>();
    for (int u = 0; u < s.policy_updates; ++u) sac_update(stats);
  }
  const int n = stats.sac_updates;
  const double q_loss = mean_or_nan(stats.q_loss, n), policy_loss = mean_or_nan(stats.policy_loss, n);
  if (n > 0) {
    runner_.check_finite("q_loss", q_loss);
    runner_.check_finite("policy_loss", policy_loss);
  }
  const double stability_loss = mean_or_nan(stats.stability_loss, stats.stability_updates);
  if (stats.stability_updates > 0) runner_.check_finite("stability_loss", stability_loss);
  runner_.check_parameters("policy", *sac_->policy());
  runner_.check_parameters("critic", *sac_->critic());
  runner_.check_parameters("model", *model_);
  runner_.check_parameters("metric", *metric_);

  IterationStats out;
  out.iteration = runner_.iteration() + 1;
  out.train_return = runner_.take_train_return();
  out.values = {{"dynamics_loss", stats.dynamics_loss},
                {"metric_loss", stats.metric_loss},
                {"contraction_rate", stats.contraction_rate},
                {"energy_ratio", stats.energy_ratio},
                {"policy_loss", policy_loss},
                {"q_loss", q_loss},
                {"entropy_alpha", sac_->alpha()},
                {"beta_stab", stats.beta_stab},
                {"metric_condition", stats.metric_condition},
                {"metric_lambda_min", stats.metric_lambda_min},
                {"metric_lambda_max", stats.metric_lambda_max},
                {"stability_loss", stability_loss}};
  runner_.finish_iteration();
  out.env_steps = runner_.env_steps();
  return out;
}

EvalResult CdmAgent::evaluate(int episodes, uint64_t seed) {
  return runner_.evaluate(acting(*sac_, true), episodes, seed);
}

std::string CdmAgent::fingerprint() const {
  const auto& spec = runner_.spec();
  const auto& c = settings_;
  return fmt::format("algo=cdm env={} obs={} act={} sac={}x{} model={}x{}x{} bn={} metric={}x{}", spec.name,
                     spec.obs_dim, spec.act_dim, c.sac.hidden_width, c.sac.hidden_layers, c.model.members,
                     c.model.hidden, c.model.layers, c.model.batch_norm, c.metric.hidden, c.metric.layers);
}

void CdmAgent::save(torch::serialize::OutputArchive& archive) const {
  torch::serialize::OutputArchive runner, sac, model, model_opt, metric, metric_opt, rollouts;
  runner_.save(runner);
  sac_->save(sac);
  model_->save(model);
  model_trainer_->optimizer().save(model_opt);
  metric_->save(metric);
  metric_learner_->optimizer().save(metric_opt);
  rollouts_.save(rollouts);
  archive.write("runner", runner);
  archive.write("sac", sac);
  archive.write("model", model);
  archive.write("model_optim", model_opt);
  archive.write("metric", metric);
  archive.write("metric_optim", metric_opt);
  archive.write("rollouts", rollouts);
  archive.write("counters", torch::tensor({model_trainings_, metric_learner_->updates()}));
  const auto st = stability_.state();
  archive.write("stability", torch::tensor({st.value, st.last_return, st.has_return ? 1.0 : 0.0}, torch::kDouble));
}

void CdmAgent::load(torch::serialize::InputArchive& archive) {
  torch::serialize::InputArchive runner, sac, model, model_opt, metric, metric_opt, rollouts;
  torch::Tensor counters, stab;
  archive.read("runner", runner);
  archive.read("sac", sac);
  archive.read("model", model);
  archive.read("model_optim", model_opt);
  archive.read("metric", metric);
  archive.read("metric_optim", metric_opt);
  archive.read("rollouts", rollouts);
  archive.read("counters", counters);
  archive.read("stability", stab);
  if (counters.numel() != 2 || stab.numel() != 3) throw Error("checkpoint: malformed CDM counters");
  sac_->load(sac);
  runner_.load(runner);
  model_->load(model);
  model_trainer_->optimizer().load(model_opt, "model_optim");
  metric_->load(metric);
  metric_learner_->optimizer().load(metric_opt, "metric_optim");
  rollouts_.load(rollouts);
  model_->eval();
  model_trainings_ = counters[0].item<int64_t>();
  metric_learner_->set_updates(counters[1].item<int64_t>());
  stability_.set_state({stab[0].item<double>(), stab[1].item<double>(), stab[2].item<double>() != 0.0});
}

}  // namespace cdm::agents
