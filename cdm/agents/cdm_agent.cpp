#include "cdm/agents/cdm_agent.h"

#include <cmath>

#include <fmt/format.h>

#include "cdm/agents/sac_agent.h"
#include "cdm/nn/mlp.h"

namespace cdm::agents {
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

void CdmSettings::validate() const { schedule.validate(); }

CdmAgent::CdmAgent(const RunConfig& config, torch::Device device)
    : settings_(config.settings<CdmSettings>()),
      device_(device),
      core_(config, settings_.schedule, settings_.sac, settings_.model, settings_.model_optim, device),
      stability_(settings_.stability) {
  metric_ = models::ContractionMetric(core_.runner().spec().obs_dim, settings_.metric);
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
  ClosedLoopView v = core_.closed_loop_view();
  auto metric = metric_.ptr();
  v.metric = [metric](const torch::Tensor& x) { return metric->forward(x); };
  v.alpha = settings_.contraction.alpha;
  return v;
}

bool CdmAgent::stability_enabled() const { return stability_.value() > 0.0 && core_.model_trained(); }

CdmAgent::ClosedLoop CdmAgent::closed_loop(models::GaussianPolicy& policy) {
  ClosedLoop c;
  c.f = core_.member_dynamics();
  c.pi = [&policy](const torch::Tensor& x) { return policy->mean_action(x); };
  c.tangents.f = core_.member_tangent();
  c.tangents.controller = [&policy](const torch::Tensor& x, const torch::Tensor& dx) {
    return policy->mean_action_tangent(x, dx);
  };
  if (settings_.displacement.reduce == "weighted") {
    auto model = core_.model().ptr();
    const auto weights = [model] { return model->weights(); };
    c.f = contraction::combined_dynamics(std::move(c.f), weights);
    c.tangents.f = contraction::combined_tangent(std::move(c.tangents.f), weights);
  }
  return c;
}

void CdmAgent::sac_update(Stats& stats) {
  const auto& s = settings_.schedule;
  const auto batch = core_.sac_batch();
  ExtraPolicyLoss extra;
  if (stability_enabled() && core_.sac().updates() % s.stability_every == 0) {
    const double weight = stability_.value();
    stats.beta_stab = weight;
    const double beta = contraction::annealed_beta(settings_.contraction, metric_learner_->updates());
    const int64_t m = std::min<int64_t>(s.stability_batch, batch.size());
    const auto act = batch.act.slice(0, 0, m);
    extra = [this, weight, beta, m, act](models::GaussianPolicy& policy, const torch::Tensor& obs) {
      // The term trains the policy only: no gradient into the model.
      nn::FrozenParameters frozen(*core_.model());
      const auto [f, pi, tangents] = closed_loop(policy);
      return weight * contraction::policy_stability_term(metric_, f, pi, obs.slice(0, 0, m), act,
                                                         settings_.displacement, settings_.contraction, beta,
                                                         tangents);
    };
  }
  core_.sac_update(batch, extra, stats.sac);
}

void CdmAgent::train_metric(Stats& stats) {
  const auto [f, pi, tangents] = closed_loop(core_.sac().policy());
  double sum = 0.0;
  const int updates = settings_.schedule.metric_updates;
  auto& runner = core_.runner();
  for (int i = 0; i < updates; ++i) {
    const auto b = runner.replay().sample(settings_.schedule.batch_size, runner.rng(), device_);
    const auto s = metric_learner_->update(f, pi, b.obs, b.act, tangents);
    sum += s.loss;
    stats.contraction_rate = s.diagnostics.contraction_rate;
    stats.energy_ratio = s.diagnostics.energy_ratio;
  }
  stats.metric_loss = updates > 0 ? sum / updates : std::nan("");
  if (updates > 0) runner.check_finite("metric_loss", stats.metric_loss);
}

IterationStats CdmAgent::iterate() {
  const double nan = std::nan("");
  Stats stats{nan, nan, nan, nan, nan, nan, nan, 0.0, {}};
  auto& runner = core_.runner();
  if (runner.in_iteration()) {  // continuing an iteration stopped part-way: its totals so far
    const auto kept = runner.kept_sums(ModelBasedSac::SacTotals::kValues + 1);
    stats.sac = ModelBasedSac::SacTotals::from_values(kept);
    stats.beta_stab = kept.back();
  }
  const auto step = [&] { sac_update(stats); };
  if (!core_.collect(step)) {
    auto kept = stats.sac.values();
    kept.push_back(stats.beta_stab);
    return runner.stop_iteration(std::move(kept));
  }
  if (core_.ready()) {
    stats.dynamics_loss = core_.train_model();
    {
      torch::NoGradGuard no_grad;
      const auto [mean, std] = core_.state_normalization();
      metric_->set_input_normalization(mean, std);
    }
    if (settings_.schedule.metric_updates > 0 && !settings_.metric.fixed_identity) train_metric(stats);
    core_.refresh_rollouts();
    const auto spectrum = metric_->spectrum(core_.spectrum_states());
    stats.metric_condition = spectrum.condition.mean().item<double>();
    stats.metric_lambda_min = spectrum.lambda_min.min().item<double>();
    stats.metric_lambda_max = spectrum.lambda_max.max().item<double>();
    core_.policy_updates(step);
  }
  core_.check(stats.sac, "stability_loss");
  runner.check_parameters("metric", *metric_);

  IterationStats out;
  out.iteration = runner.iteration() + 1;
  out.train_return = runner.take_train_return();
  out.values = {{"dynamics_loss", stats.dynamics_loss},
                {"metric_loss", stats.metric_loss},
                {"contraction_rate", stats.contraction_rate},
                {"energy_ratio", stats.energy_ratio},
                {"policy_loss", stats.sac.mean_policy_loss()},
                {"q_loss", stats.sac.mean_q_loss()},
                {"entropy_alpha", core_.sac().alpha()},
                {"beta_stab", stats.beta_stab},
                {"metric_condition", stats.metric_condition},
                {"metric_lambda_min", stats.metric_lambda_min},
                {"metric_lambda_max", stats.metric_lambda_max},
                {"stability_loss", stats.sac.mean_extra_loss()}};
  runner.finish_iteration();
  out.env_steps = runner.env_steps();
  return out;
}

EvalResult CdmAgent::evaluate(int episodes, uint64_t seed) {
  return core_.runner().evaluate(acting(core_.sac(), true), episodes, seed);
}

std::string CdmAgent::fingerprint() const {
  const auto& spec = core_.runner().spec();
  const auto& c = settings_;
  return fmt::format("algo=cdm env={} obs={} act={} sac={}x{} model={}x{}x{} bn={} metric={}x{}", spec.name,
                     spec.obs_dim, spec.act_dim, c.sac.hidden_width, c.sac.hidden_layers, c.model.members,
                     c.model.hidden, c.model.layers, c.model.batch_norm, c.metric.hidden, c.metric.layers);
}

void CdmAgent::save(torch::serialize::OutputArchive& archive) const {
  core_.save(archive);
  torch::serialize::OutputArchive metric, metric_opt;
  metric_->save(metric);
  metric_learner_->optimizer().save(metric_opt);
  archive.write("metric", metric);
  archive.write("metric_optim", metric_opt);
  archive.write("counters", torch::tensor({core_.model_trainings(), metric_learner_->updates()}));
  const auto st = stability_.state();
  archive.write("stability", torch::tensor({st.value, st.last_return, st.has_return ? 1.0 : 0.0}, torch::kDouble));
}

void CdmAgent::load(torch::serialize::InputArchive& archive) {
  torch::serialize::InputArchive metric, metric_opt;
  torch::Tensor counters, stab;
  archive.read("metric", metric);
  archive.read("metric_optim", metric_opt);
  archive.read("counters", counters);
  archive.read("stability", stab);
  if (counters.numel() != 2 || stab.numel() != 3) throw Error("checkpoint: malformed CDM counters");
  core_.load(archive);
  metric_->load(metric);
  metric_learner_->optimizer().load(metric_opt, "metric_optim");
  core_.set_model_trainings(counters[0].item<int64_t>());
  metric_learner_->set_updates(counters[1].item<int64_t>());
  stability_.set_state({stab[0].item<double>(), stab[1].item<double>(), stab[2].item<double>() != 0.0});
}

}  // namespace cdm::agents
