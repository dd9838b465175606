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

void LearnedCcmSettings::validate() const { schedule.validate(); }

LearnedCcm::LearnedCcm(const agents::RunConfig& config, torch::Device device)
    : settings_(config.settings<LearnedCcmSettings>()),
      device_(device),
      core_(config, settings_.schedule, settings_.sac, settings_.model, settings_.model_optim, device),
      metric_(make_metric(core_.runner().spec().obs_dim, settings_.metric, device)),
      metric_opt_(metric_->parameters(), models::adam_options(settings_.metric_optim)) {}

std::vector<std::string> LearnedCcm::stat_columns() const {
  return {"dynamics_loss", "metric_loss",       "condition_loss",    "bound_loss", "violation_fraction",
          "policy_loss",   "q_loss",            "entropy_alpha",     "ccm_loss",   "metric_lambda_min",
          "metric_lambda_max"};
}

ClosedLoopLinearization LearnedCcm::linearize(models::GaussianPolicy& policy, const torch::Tensor& x) {
  contraction::DynamicsTangent f = core_.member_tangent();
  if (settings_.ccm.jacobian == "combined") {
    auto model = core_.model().ptr();
    f = contraction::combined_tangent(std::move(f), [model] { return model->weights(); });
  }
  const contraction::ControllerTangent pi = [&policy](const torch::Tensor& obs, const torch::Tensor& d_obs) {
    return policy->mean_action_tangent(obs, d_obs);
  };
  return closed_loop_jacobian(f, pi, x);
}

torch::Tensor LearnedCcm::policy_term(models::GaussianPolicy& policy, const torch::Tensor& obs) {
  // The term trains the policy only: no gradient into the model or W.
  nn::FrozenParameters frozen_model(*core_.model());
  nn::FrozenParameters frozen_metric(*metric_);
  const auto lin = linearize(policy, obs);
  return settings_.ccm.beta * ccm_terms(metric_, lin, obs, settings_.ccm).condition_loss;
}

void LearnedCcm::sac_update(Stats& stats) {
  const auto& s = settings_.schedule;
  const auto batch = core_.sac_batch();
  agents::ExtraPolicyLoss extra;
  if (term_enabled() && core_.sac().updates() % s.stability_every == 0) {
    const int64_t m = std::min<int64_t>(s.stability_batch, batch.size());
    extra = [this, m](models::GaussianPolicy& policy, const torch::Tensor& obs) {
      return policy_term(policy, obs.slice(0, 0, m));
    };
  }
  core_.sac_update(batch, extra, stats.sac);
}

void LearnedCcm::train_metric(Stats& stats) {
  double loss = 0.0, condition = 0.0, bound = 0.0, violation = 0.0;
  const int updates = settings_.schedule.metric_updates;
  auto& runner = core_.runner();
  for (int i = 0; i < updates; ++i) {
    const auto x = runner.replay().sample(settings_.schedule.batch_size, runner.rng(), device_).obs;
    ClosedLoopLinearization lin;
    {
      // Policy and model fixed: A_cl and x' are data for W.
      torch::NoGradGuard no_grad;
      lin = linearize(core_.sac().policy(), x);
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
  if (updates > 0) runner.check_finite("metric_loss", stats.metric_loss);
}

agents::IterationStats LearnedCcm::iterate() {
  const double nan = std::nan("");
  Stats stats{nan, nan, nan, nan, nan, nan, nan, {}};
  auto& runner = core_.runner();
  using SacTotals = agents::ModelBasedSac::SacTotals;
  // Continuing an iteration stopped part-way: its totals so far.
  if (runner.in_iteration()) stats.sac = SacTotals::from_values(runner.kept_sums(SacTotals::kValues));
  const auto step = [&] { sac_update(stats); };
  if (!core_.collect(step)) return runner.stop_iteration(stats.sac.values());
  if (core_.ready()) {
    stats.dynamics_loss = core_.train_model();
    {
      torch::NoGradGuard no_grad;
      const auto [mean, std] = core_.state_normalization();
      metric_->set_input_normalization(mean, std);
    }
    if (settings_.schedule.metric_updates > 0) train_metric(stats);
    core_.refresh_rollouts();
    const auto spectrum = metric_->spectrum(core_.spectrum_states());
    stats.metric_lambda_min = spectrum.lambda_min.min().item<double>();
    stats.metric_lambda_max = spectrum.lambda_max.max().item<double>();
    core_.policy_updates(step);
  }
  core_.check(stats.sac, "ccm_loss");
  runner.check_parameters("metric", *metric_);

  agents::IterationStats out;
  out.iteration = runner.iteration() + 1;
  out.train_return = runner.take_train_return();
  out.values = {{"dynamics_loss", stats.dynamics_loss},
                {"metric_loss", stats.metric_loss},
                {"condition_loss", stats.condition_loss},
                {"bound_loss", stats.bound_loss},
                {"violation_fraction", stats.violation_fraction},
                {"policy_loss", stats.sac.mean_policy_loss()},
                {"q_loss", stats.sac.mean_q_loss()},
                {"entropy_alpha", core_.sac().alpha()},
                {"ccm_loss", stats.sac.mean_extra_loss()},
                {"metric_lambda_min", stats.metric_lambda_min},
                {"metric_lambda_max", stats.metric_lambda_max}};
  runner.finish_iteration();
  out.env_steps = runner.env_steps();
  return out;
}

agents::EvalResult LearnedCcm::evaluate(int episodes, uint64_t seed) {
  return core_.runner().evaluate(agents::acting(core_.sac(), true), episodes, seed);
}

agents::ClosedLoopView LearnedCcm::closed_loop_view() {
  agents::ClosedLoopView v = core_.closed_loop_view();
  // C ≺ 0 under W is contraction under M = W⁻¹ (A_clᵀ M(x') A_cl ⪯ α² M(x)).
  auto metric = metric_.ptr();
  v.metric = [metric](const torch::Tensor& x) { return torch::linalg_inv(metric->forward(x).to(torch::kDouble)); };
  v.alpha = settings_.ccm.alpha;
  return v;
}

std::string LearnedCcm::fingerprint() const {
  const auto& spec = core_.runner().spec();
  const auto& c = settings_;
  return fmt::format("algo=learned_ccm env={} obs={} act={} sac={}x{} model={}x{}x{} bn={} metric={}x{}", spec.name,
                     spec.obs_dim, spec.act_dim, c.sac.hidden_width, c.sac.hidden_layers, c.model.members,
                     c.model.hidden, c.model.layers, c.model.batch_norm, c.metric.hidden, c.metric.layers);
}

void LearnedCcm::save(torch::serialize::OutputArchive& archive) const {
  core_.save(archive);
  torch::serialize::OutputArchive metric, metric_opt;
  metric_->save(metric);
  metric_opt_.save(metric_opt);
  archive.write("metric", metric);
  archive.write("metric_optim", metric_opt);
  archive.write("counters", torch::tensor({core_.model_trainings(), metric_updates_}));
}

void LearnedCcm::load(torch::serialize::InputArchive& archive) {
  torch::serialize::InputArchive metric, metric_opt;
  torch::Tensor counters;
  archive.read("metric", metric);
  archive.read("metric_optim", metric_opt);
  archive.read("counters", counters);
  if (counters.numel() != 2) throw Error("checkpoint: malformed learned-CCM counters");
  core_.load(archive);
  metric_->load(metric);
  metric_opt_.load(metric_opt, "metric_optim");
  core_.set_model_trainings(counters[0].item<int64_t>());
  metric_updates_ = counters[1].item<int64_t>();
}

}  // namespace cdm::baselines
