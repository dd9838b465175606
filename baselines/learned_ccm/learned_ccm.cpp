#include "baselines/learned_ccm/learned_ccm.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "cdm/agents/sac_agent.h"
#include "cdm/core/error.h"
#include "cdm/nn/gradients.h"
#include "cdm/nn/mlp.h"

namespace cdm::baselines {
namespace {

double mean_or_nan(double sum, int count) { return count > 0 ? sum / count : std::nan(""); }

int64_t rollout_capacity(const agents::CdmSchedule& s) {
  return std::max<int64_t>(1, int64_t{s.rollout_batch} * s.rollout_horizon * s.model_retain_iterations);
}

DualMetric make_metric(int64_t n, const DualMetricConfig& c, torch::Device device) {
  DualMetric m(n, c);
  m->to(device);
  return m;
}

}  // namespace

LearnedCcmSettings::LearnedCcmSettings() {
  // CDM's learning rate and gradient-norm clip for the SAC networks.
  sac.lr = 1e-3;
  sac.grad_clip = 1.0;
}

void LearnedCcmSettings::visit(config::Visitor& v) {
  v.section("schedule", schedule, "data collection and update schedule (CDM's; the stability term is the CCM term)");
  v.section("sac", sac, "SAC learner of the policy and critics");
  v.section("model", model, "dynamics ensemble");
  v.section("model_optim", model_optim, "optimiser of the dynamics ensemble");
  v.section("metric", metric, "C3M's dual metric W(x) = A(x)^T A(x) + w_lb I");
  v.section("metric_optim", metric_optim, "optimiser of the dual metric");
  v.section("ccm", ccm, "C3M's contraction condition on the learned closed loop");
}

void LearnedCcmSettings::validate() const {
  if (schedule.real_ratio < 1.0 && schedule.rollout_batch == 0) {
    throw ConfigError("schedule.rollout_batch is 0 but schedule.real_ratio < 1 asks for model rollouts");
  }
}

LearnedCcm::LearnedCcm(const agents::RunConfig& config, torch::Device device)
    : settings_(config.settings<LearnedCcmSettings>()),
      device_(device),
      runner_(config, settings_.schedule),
      metric_(make_metric(runner_.spec().obs_dim, settings_.metric, device)),
      metric_opt_(metric_->parameters(), models::adam_options(settings_.metric_optim)),
      rollouts_(runner_.spec().obs_dim, runner_.spec().act_dim, rollout_capacity(settings_.schedule)) {
  const auto& spec = runner_.spec();
  sac_ = std::make_unique<agents::SacLearner>(spec.obs_dim, spec.act_dim, spec.act_low, spec.act_high,
                                              settings_.sac, device_);
  model_ = models::DynamicsEnsemble(spec.obs_dim, spec.act_dim, settings_.model);
  model_->to(device_);
  model_trainer_ = std::make_unique<models::EnsembleTrainer>(model_, settings_.model_optim);
}

std::vector<std::string> LearnedCcm::stat_columns() const {
  return {"dynamics_loss", "metric_loss",       "condition_loss",    "bound_loss", "violation_fraction",
          "policy_loss",   "q_loss",            "entropy_alpha",     "ccm_loss",   "metric_lambda_min",
          "metric_lambda_max"};
}

ClosedLoopLinearization LearnedCcm::linearize(models::GaussianPolicy& policy, const torch::Tensor& x) {
  contraction::DynamicsTangent f = [this](const torch::Tensor& obs, const torch::Tensor& act,
                                          const torch::Tensor& d_obs, const torch::Tensor& d_act) {
    return model_->predict_members_tangent(obs, act, d_obs, d_act);
  };
  if (settings_.ccm.jacobian == "combined") {
    f = contraction::combined_tangent(std::move(f), [this] { return model_->weights(); });
  }
  const contraction::ControllerTangent pi = [&policy](const torch::Tensor& obs, const torch::Tensor& d_obs) {
    return policy->mean_action_tangent(obs, d_obs);
  };
  return closed_loop_jacobian(f, pi, x);
}

torch::Tensor LearnedCcm::policy_term(models::GaussianPolicy& policy, const torch::Tensor& obs) {
  // The term trains the policy only: no gradient into the model or W.
  nn::FrozenParameters frozen_model(*model_);
  nn::FrozenParameters frozen_metric(*metric_);
  const auto lin = linearize(policy, obs);
  return settings_.ccm.beta * ccm_terms(metric_, lin, obs, settings_.ccm).condition_loss;
}

void LearnedCcm::sac_update(Stats& stats) {
  const auto& s = settings_.schedule;
  const auto batch =
      rollouts_.mixed_batch(runner_.replay(), settings_.sac.batch_size, s.real_ratio, runner_.rng(), device_);
  agents::ExtraPolicyLoss extra;
  const bool joins = term_enabled() && sac_->updates() % s.stability_every == 0;
  if (joins) {
    const int64_t m = std::min<int64_t>(s.stability_batch, batch.size());
    extra = [this, m](models::GaussianPolicy& policy, const torch::Tensor& obs) {
      return policy_term(policy, obs.slice(0, 0, m));
    };
  }
  const auto r = sac_->update(batch, extra);
  stats.q_loss += r.q_loss.item<double>();
  stats.policy_loss += r.policy_loss.item<double>();
  if (joins) {
    stats.ccm_loss += r.extra_loss.item<double>();
    ++stats.ccm_updates;
  }
  ++stats.sac_updates;
}

void LearnedCcm::train_model(Stats& stats) {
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

void LearnedCcm::train_metric(Stats& stats) {
  double loss = 0.0, condition = 0.0, bound = 0.0, violation = 0.0;
  const int updates = settings_.schedule.metric_updates;
  for (int i = 0; i < updates; ++i) {
    const auto x = runner_.replay().sample(settings_.schedule.batch_size, runner_.rng(), device_).obs;
    ClosedLoopLinearization lin;
    {
      // Policy and model fixed: A_cl and x' are data for W.
      torch::NoGradGuard no_grad;
      lin = linearize(sac_->policy(), x);
    }
    const auto t = ccm_terms(metric_, lin, x, settings_.ccm);
    const auto total = t.condition_loss + t.bound_loss;
    metric_opt_.zero_grad();
    total.backward();
    nn::clip_grad_norm(metric_opt_.parameters(), settings_.metric_optim.grad_clip);
    metric_opt_.step();
    ++metric_updates_;
    loss += total.item<double>();
    condition += t.condition_loss.item<double>();
    bound += t.bound_loss.item<double>();
    violation += t.violation_fraction.item<double>();
  }
  stats.metric_loss = mean_or_nan(loss, updates);
  stats.condition_loss = mean_or_nan(condition, updates);
  stats.bound_loss = mean_or_nan(bound, updates);
  stats.violation_fraction = mean_or_nan(violation, updates);
  if (updates > 0) runner_.check_finite("metric_loss", stats.metric_loss);
}

void LearnedCcm::refresh_rollouts() {
  const auto& s = settings_.schedule;
  const auto& env = runner_.env();
  rollouts_.refresh(
      runner_.replay(), s.rollout_batch, s.rollout_horizon,
      [this](const torch::Tensor& obs) { return sac_->act(obs, /*deterministic=*/false); },
      [this](const torch::Tensor& obs, const torch::Tensor& act) { return model_->sample_next(obs, act); },
      [&env](const torch::Tensor& o, const torch::Tensor& a, const torch::Tensor& n) { return env.reward(o, a, n); },
      [&env](const torch::Tensor& n) { return env.terminated(n); }, runner_.rng(), device_);
}

agents::IterationStats LearnedCcm::iterate() {
  const auto& s = settings_.schedule;
  const double nan = std::nan("");
  Stats stats{nan, nan, nan, nan, nan, nan, nan};
  const int64_t ready_at = runner_.ready_at(std::max<int64_t>(settings_.sac.batch_size, s.batch_size));
  runner_.collect_iteration(agents::acting(*sac_, false), ready_at, [&] {
    for (int u = 0; u < s.updates_per_step; ++u) sac_update(stats);
  });
  if (runner_.env_steps() >= ready_at) {
    if (s.model_updates > 0 || model_trainings_ == 0) train_model(stats);
    if (s.metric_updates > 0) train_metric(stats);
    refresh_rollouts();
    const auto& real = runner_.replay();
    const auto states = real.sample(std::min<int64_t>(256, real.size()), runner_.rng(), device_).obs;
    const auto spectrum = metric_->spectrum(states);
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
  const double ccm_loss = mean_or_nan(stats.ccm_loss, stats.ccm_updates);
  if (stats.ccm_updates > 0) runner_.check_finite("ccm_loss", ccm_loss);
  runner_.check_parameters("policy", *sac_->policy());
  runner_.check_parameters("critic", *sac_->critic());
  runner_.check_parameters("model", *model_);
  runner_.check_parameters("metric", *metric_);

  agents::IterationStats out;
  out.iteration = runner_.iteration() + 1;
  out.train_return = runner_.take_train_return();
  out.values = {{"dynamics_loss", stats.dynamics_loss},
                {"metric_loss", stats.metric_loss},
                {"condition_loss", stats.condition_loss},
                {"bound_loss", stats.bound_loss},
                {"violation_fraction", stats.violation_fraction},
                {"policy_loss", policy_loss},
                {"q_loss", q_loss},
                {"entropy_alpha", sac_->alpha()},
                {"ccm_loss", ccm_loss},
                {"metric_lambda_min", stats.metric_lambda_min},
                {"metric_lambda_max", stats.metric_lambda_max}};
  runner_.finish_iteration();
  out.env_steps = runner_.env_steps();
  return out;
}

agents::EvalResult LearnedCcm::evaluate(int episodes, uint64_t seed) {
  return runner_.evaluate(agents::acting(*sac_, true), episodes, seed);
}

agents::ClosedLoopView LearnedCcm::closed_loop_view() {
  agents::ClosedLoopView v;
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
  // C ≺ 0 under W is contraction under M = W⁻¹ (A_clᵀ M(x') A_cl ⪯ α² M(x)).
  v.metric = [this](const torch::Tensor& x) { return torch::linalg_inv(metric_->forward(x).to(torch::kDouble)); };
  v.alpha = settings_.ccm.alpha;
  v.states = runner_.replay().stored().obs;
  return v;
}

std::string LearnedCcm::fingerprint() const {
  const auto& spec = runner_.spec();
  const auto& c = settings_;
  return fmt::format("algo=learned_ccm env={} obs={} act={} sac={}x{} model={}x{}x{} bn={} metric={}x{}", spec.name,
                     spec.obs_dim, spec.act_dim, c.sac.hidden_width, c.sac.hidden_layers, c.model.members,
                     c.model.hidden, c.model.layers, c.model.batch_norm, c.metric.hidden, c.metric.layers);
}

void LearnedCcm::save(torch::serialize::OutputArchive& archive) const {
  torch::serialize::OutputArchive runner, sac, model, model_opt, metric, metric_opt, rollouts;
  runner_.save(runner);
  sac_->save(sac);
  model_->save(model);
  model_trainer_->optimizer().save(model_opt);
  metric_->save(metric);
  metric_opt_.save(metric_opt);
  rollouts_.save(rollouts);
  archive.write("runner", runner);
  archive.write("sac", sac);
  archive.write("model", model);
  archive.write("model_optim", model_opt);
  archive.write("metric", metric);
  archive.write("metric_optim", metric_opt);
  archive.write("rollouts", rollouts);
  archive.write("counters", torch::tensor({model_trainings_, metric_updates_}));
}

void LearnedCcm::load(torch::serialize::InputArchive& archive) {
  torch::serialize::InputArchive runner, sac, model, model_opt, metric, metric_opt, rollouts;
  torch::Tensor counters;
  archive.read("runner", runner);
  archive.read("sac", sac);
  archive.read("model", model);
  archive.read("model_optim", model_opt);
  archive.read("metric", metric);
  archive.read("metric_optim", metric_opt);
  archive.read("rollouts", rollouts);
  archive.read("counters", counters);
  if (counters.numel() != 2) throw Error("checkpoint: malformed learned-CCM counters");
  sac_->load(sac);
  runner_.load(runner);
  model_->load(model);
  model_trainer_->optimizer().load(model_opt, "model_optim");
  metric_->load(metric);
  metric_opt_.load(metric_opt, "metric_optim");
  rollouts_.load(rollouts);
  model_->eval();
  model_trainings_ = counters[0].item<int64_t>();
  metric_updates_ = counters[1].item<int64_t>();
}

}  // namespace cdm::baselines
