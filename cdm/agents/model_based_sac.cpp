#include "cdm/agents/model_based_sac.h"

#include <algorithm>
#include <cmath>

#include "cdm/agents/checkpoint_state.h"
#include "cdm/agents/sac_agent.h"
#include "cdm/core/error.h"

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

void CdmSchedule::validate() const {
  if (real_ratio < 1.0 && rollout_batch == 0) {
    throw ConfigError("schedule.rollout_batch is 0 but schedule.real_ratio < 1 asks for model rollouts");
  }
}

double ModelBasedSac::SacTotals::mean_q_loss() const { return mean_or_nan(q_loss, updates); }
double ModelBasedSac::SacTotals::mean_policy_loss() const { return mean_or_nan(policy_loss, updates); }
double ModelBasedSac::SacTotals::mean_extra_loss() const { return mean_or_nan(extra_loss, extra_updates); }

std::vector<double> ModelBasedSac::SacTotals::values() const {
  return {q_loss, policy_loss, extra_loss, static_cast<double>(updates), static_cast<double>(extra_updates)};
}

ModelBasedSac::SacTotals ModelBasedSac::SacTotals::from_values(const std::vector<double>& values) {
  if (values.size() < kValues) throw Error("checkpoint: the iteration's SAC totals are incomplete");
  SacTotals t;
  t.q_loss = values[0];
  t.policy_loss = values[1];
  t.extra_loss = values[2];
  t.updates = count_from_double(values[3], "checkpoint: the iteration's SAC updates");
  t.extra_updates = count_from_double(values[4], "checkpoint: the iteration's extra-term updates");
  return t;
}

ModelBasedSac::ModelBasedSac(const RunConfig& config, const CdmSchedule& schedule, const SacConfig& sac,
                             const models::DynamicsEnsembleConfig& model,
                             const models::OptimizerConfig& model_optim, torch::Device device)
    : schedule_(schedule),
      sac_batch_size_(sac.batch_size),
      members_(model.members),
      device_(device),
      runner_(config, schedule),
      rollouts_(runner_.spec().obs_dim, runner_.spec().act_dim, rollout_capacity(schedule)) {
  const auto& spec = runner_.spec();
  sac_ = std::make_unique<SacLearner>(spec.obs_dim, spec.act_dim, spec.act_low, spec.act_high, sac, device_);
  model_ = models::DynamicsEnsemble(spec.obs_dim, spec.act_dim, model);
  model_->to(device_);
  model_trainer_ = std::make_unique<models::EnsembleTrainer>(model_, model_optim);
}

int64_t ModelBasedSac::ready_at() const {
  return runner_.ready_at(std::max<int64_t>(sac_batch_size_, schedule_.batch_size));
}

bool ModelBasedSac::collect(const std::function<void()>& sac_step) {
  return runner_.collect_iteration(acting(*sac_, false), ready_at(), [&] {
    for (int u = 0; u < schedule_.updates_per_step; ++u) sac_step();
  });
}

void ModelBasedSac::policy_updates(const std::function<void()>& sac_step) {
  for (int u = 0; u < schedule_.policy_updates; ++u) sac_step();
}

data::Batch ModelBasedSac::sac_batch() {
  return rollouts_.mixed_batch(runner_.replay(), sac_batch_size_, schedule_.real_ratio, runner_.rng(), device_);
}

void ModelBasedSac::sac_update(const data::Batch& batch, const ExtraPolicyLoss& extra, SacTotals& totals) {
  const auto r = sac_->update(batch, extra);
  totals.q_loss += r.q_loss.item<double>();
  totals.policy_loss += r.policy_loss.item<double>();
  if (extra) {
    totals.extra_loss += r.extra_loss.item<double>();
    ++totals.extra_updates;
  }
  ++totals.updates;
}

double ModelBasedSac::train_model() {
  if (schedule_.model_updates == 0 && model_trainings_ > 0) return std::nan("");
  const auto& real = runner_.replay();
  const auto all = real.stored();
  model_->fit_normalizers(all.obs.to(device_), all.act.to(device_), all.next_obs.to(device_));
  double sum = 0.0;
  const int updates = schedule_.model_updates;
  for (int i = 0; i < updates; ++i) {
    const auto b = real.sample_bootstrap(members_, schedule_.batch_size, runner_.rng(), device_);
    sum += model_trainer_->step(b.obs, b.act, b.next_obs);
  }
  model_->eval();
  const double loss = mean_or_nan(sum, updates);
  if (updates > 0) runner_.check_finite("dynamics_loss", loss);
  ++model_trainings_;
  return loss;
}

std::pair<torch::Tensor, torch::Tensor> ModelBasedSac::state_normalization() const {
  const auto n = runner_.spec().obs_dim;
  return {model_->in_mean.slice(0, 0, n), model_->in_std.slice(0, 0, n)};
}

void ModelBasedSac::refresh_rollouts() {
  const auto& env = runner_.env();
  rollouts_.refresh(
      runner_.replay(), schedule_.rollout_batch, schedule_.rollout_horizon,
      [this](const torch::Tensor& obs) { return sac_->act(obs, /*deterministic=*/false); },
      [this](const torch::Tensor& obs, const torch::Tensor& act) { return model_->sample_next(obs, act); },
      [&env](const torch::Tensor& o, const torch::Tensor& a, const torch::Tensor& n) { return env.reward(o, a, n); },
      [&env](const torch::Tensor& n) { return env.terminated(n); }, runner_.rng(), device_);
}

torch::Tensor ModelBasedSac::spectrum_states() {
  const auto& real = runner_.replay();
  return real.sample(std::min<int64_t>(256, real.size()), runner_.rng(), device_).obs;
}

void ModelBasedSac::check(const SacTotals& totals, const char* extra) const {
  if (totals.updates > 0) {
    runner_.check_finite("q_loss", totals.mean_q_loss());
    runner_.check_finite("policy_loss", totals.mean_policy_loss());
  }
  if (totals.extra_updates > 0) runner_.check_finite(extra, totals.mean_extra_loss());
  runner_.check_parameters("policy", *sac_->policy());
  runner_.check_parameters("critic", *sac_->critic());
  runner_.check_parameters("model", *model_);
}

contraction::Dynamics ModelBasedSac::member_dynamics() {
  auto model = model_.ptr();
  return [model](const torch::Tensor& x, const torch::Tensor& u) { return model->predict_members(x, u); };
}

contraction::DynamicsTangent ModelBasedSac::member_tangent() {
  auto model = model_.ptr();
  return [model](const torch::Tensor& x, const torch::Tensor& u, const torch::Tensor& dx, const torch::Tensor& du) {
    return model->predict_members_tangent(x, u, dx, du);
  };
}

ClosedLoopView ModelBasedSac::closed_loop_view() {
  ClosedLoopView v = policy_closed_loop_view(*sac_, runner_.replay());
  auto model = model_.ptr();
  const auto weights = [model] { return model->weights(); };
  v.model = contraction::combined_dynamics(member_dynamics(), weights);
  v.model_tangent = contraction::combined_tangent(member_tangent(), weights);
  return v;
}

void ModelBasedSac::save(torch::serialize::OutputArchive& archive) const {
  torch::serialize::OutputArchive runner, sac, model, model_opt, rollouts;
  runner_.save(runner);
  sac_->save(sac);
  model_->save(model);
  model_trainer_->optimizer().save(model_opt);
  rollouts_.save(rollouts);
  archive.write("runner", runner);
  archive.write("sac", sac);
  archive.write("model", model);
  archive.write("model_optim", model_opt);
  archive.write("rollouts", rollouts);
}

void ModelBasedSac::load(torch::serialize::InputArchive& archive) {
  torch::serialize::InputArchive runner, sac, model, model_opt, rollouts;
  archive.read("runner", runner);
  archive.read("sac", sac);
  archive.read("model", model);
  archive.read("model_optim", model_opt);
  archive.read("rollouts", rollouts);
  sac_->load(sac);
  runner_.load(runner);
  model_->load(model);
  model_trainer_->optimizer().load(model_opt, "model_optim");
  rollouts_.load(rollouts);
  model_->eval();
}

}  // namespace cdm::agents
