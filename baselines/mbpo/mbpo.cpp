#include "baselines/mbpo/mbpo.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "cdm/agents/checkpoint_state.h"
#include "cdm/agents/sac_agent.h"
#include "cdm/core/error.h"

namespace cdm::baselines {
namespace {

double mean_or_nan(double sum, double count) { return count > 0 ? sum / count : std::nan(""); }

}  // namespace

MbpoSchedule::MbpoSchedule() {
  warmup_steps = 5000;
  iteration_steps = 250;
  updates_per_step = 20;
}

void MbpoSchedule::visit(config::Visitor& v) {
  OffPolicySchedule::visit(v);
  v.field("rollout_batch", rollout_batch, "start states of the model rollouts after each model training",
          config::closed(0, 100000000));
  v.field("rollout_min_length", rollout_min_length, "rollout length k up to epoch rollout_min_epoch",
          config::closed(1, 1000));
  v.field("rollout_max_length", rollout_max_length, "rollout length k from epoch rollout_max_epoch on",
          config::closed(1, 1000));
  v.field("rollout_min_epoch", rollout_min_epoch, "epoch (counted from the end of the warm-up) at which k starts to grow",
          config::closed(0, 1000000));
  v.field("rollout_max_epoch", rollout_max_epoch,
          "epoch (counted from the end of the warm-up) at which k reaches rollout_max_length",
          config::closed(0, 1000000));
  v.field("epoch_steps", epoch_steps, "env steps per epoch of the rollout-length schedule and the model buffer",
          config::closed(1, 100000000));
  v.field("model_retain_epochs", model_retain_epochs, "epochs of model rollouts kept in the model buffer",
          config::closed(1, 1000));
  v.field("real_ratio", real_ratio, "fraction of real transitions in each SAC batch", config::closed(0, 1));
}

void MbpoSettings::visit(config::Visitor& v) {
  v.section("schedule", schedule, "data collection, model retraining, rollouts and SAC updates");
  v.section("sac", sac, "SAC learner of the policy and critics");
  v.section("model", model, "probabilistic dynamics and reward ensemble");
  v.section("model_train", model_train, "training of the ensemble");
}

void MbpoSettings::validate() const {
  models::validate_ensemble_config(model, "model");
  if (model.propagation == "ts_inf") {
    throw ConfigError("config key 'model.propagation': MBPO's rollouts are ts1 or expectation (a rollout ends when "
                      "it terminates, so particles have no fixed identity)");
  }
  if (schedule.rollout_max_epoch < schedule.rollout_min_epoch) {
    throw ConfigError(fmt::format("config keys 'schedule.rollout_min_epoch' ({}) and 'schedule.rollout_max_epoch' "
                                  "({}): the schedule must not end before it starts",
                                  schedule.rollout_min_epoch, schedule.rollout_max_epoch));
  }
  if (schedule.real_ratio < 1.0 && schedule.rollout_batch == 0) {
    throw ConfigError("config key 'schedule.rollout_batch' is 0 but 'schedule.real_ratio' < 1 asks for model rollouts");
  }
}

int mbpo_rollout_length(const MbpoSchedule& s, int64_t env_steps) {
  // Epochs count from the end of the exploration steps (jannerm/mbpo mbpo.py: `self._epoch` starts
  // after `_initial_exploration_hook`; mbrl-lib mbpo.py: `epoch = 0` after the exploration).
  const int64_t trained = std::max<int64_t>(0, env_steps - s.warmup_steps);
  const double epoch = static_cast<double>(trained / s.epoch_steps);
  const double span = std::max(1, s.rollout_max_epoch - s.rollout_min_epoch);
  const double t = std::clamp((epoch - s.rollout_min_epoch) / span, 0.0, 1.0);
  const double k = s.rollout_min_length + t * (s.rollout_max_length - s.rollout_min_length);
  return std::max(1, static_cast<int>(k));
}

Mbpo::Mbpo(const agents::RunConfig& config, torch::Device device)
    : settings_(config.settings<MbpoSettings>()),
      device_(device),
      runner_(config, settings_.schedule),
      rollouts_(runner_.spec().obs_dim, runner_.spec().act_dim, 1) {
  const auto& spec = runner_.spec();
  sac_ = std::make_unique<agents::SacLearner>(spec.obs_dim, spec.act_dim, spec.act_low, spec.act_high,
                                              settings_.sac, device_);
  model_ = models::ProbabilisticEnsemble(spec.obs_dim, spec.act_dim, /*learn_reward=*/true, settings_.model);
  model_->to(device_);
  model_->eval();
  trainer_ = std::make_unique<models::ProbabilisticTrainer>(model_, settings_.model_train);
  rollouts_.resize(model_capacity(mbpo_rollout_length(settings_.schedule, 0)));
}

int64_t Mbpo::model_capacity(int k) const {
  const auto& s = settings_.schedule;
  const double per_epoch = static_cast<double>(s.rollout_batch) * static_cast<double>(s.epoch_steps) /
                           static_cast<double>(s.iteration_steps);
  return std::max<int64_t>(1, static_cast<int64_t>(std::llround(per_epoch * k * s.model_retain_epochs)));
}

std::vector<std::string> Mbpo::stat_columns() const {
  return {"model_loss",  "model_val_mse", "model_epochs", "rollout_length",
          "model_rows",  "policy_loss",   "q_loss",       "entropy_alpha"};
}

agents::IterationStats Mbpo::iterate() {
  const auto& s = settings_.schedule;
  const double nan = std::nan("");
  // The model fit's results and the sums over the iteration's updates: fresh, or where a stop
  // part-way through the collection left them (the fit and the rollouts before it are done).
  const bool continued = runner_.in_iteration();
  auto sums = continued ? runner_.kept_sums(7) : std::vector<double>{nan, nan, nan, 0.0, 0.0, 0.0, 0.0};
  double &model_loss = sums[0], &val_mse = sums[1], &epochs = sums[2], &q_loss = sums[3], &policy_loss = sums[4],
         &updates = sums[5], &rollout_length = sums[6];
  if (!continued) rollout_length = mbpo_rollout_length(s, runner_.env_steps());
  const int k = agents::count_from_double(rollout_length, "checkpoint: the iteration's rollout length");
  const int64_t ready_at = runner_.ready_at(settings_.sac.batch_size);
  if (!continued && runner_.env_steps() >= ready_at) {
    const auto fit = trainer_->fit(runner_.replay().stored(), runner_.rng());
    model_loss = fit.train_loss;
    val_mse = fit.elite_val_mse();
    epochs = fit.epochs;
    runner_.check_finite("model_loss", model_loss);
    runner_.check_parameters("model", *model_);
    ++model_trainings_;
    rollouts_.resize(model_capacity(k));
    const auto mode = models::Propagator::mode_of(settings_.model.propagation);
    const auto& env = runner_.env();
    rollouts_.refresh(
        runner_.replay(), s.rollout_batch, k,
        [this](const torch::Tensor& obs) { return sac_->act(obs, /*deterministic=*/false); },
        [this, mode](const torch::Tensor& obs, const torch::Tensor& act) {
          models::Propagator propagate(model_, mode, obs.size(0));
          auto step = propagate.step(obs, act);
          runner_.check_finite("the model's prediction", step.next_obs.sum().item<double>() +
                                                             step.reward.sum().item<double>());
          return std::make_pair(step.next_obs, step.reward);
        },
        [&env](const torch::Tensor& n) { return env.terminated(n); }, runner_.rng(), device_);
  }
  auto update = [&] {
    const auto batch =
        rollouts_.mixed_batch(runner_.replay(), settings_.sac.batch_size, s.real_ratio, runner_.rng(), device_);
    const auto r = sac_->update(batch);
    q_loss += r.q_loss.item<double>();
    policy_loss += r.policy_loss.item<double>();
    ++updates;
  };
  if (!runner_.collect_iteration(agents::acting(*sac_, false), ready_at, [&] {
        if (model_trainings_ == 0) return;  // SAC learns from model rollouts: none before the first model
        for (int u = 0; u < s.updates_per_step; ++u) update();
      })) {
    return runner_.stop_iteration(sums);
  }
  if (model_trainings_ > 0) {
    for (int u = 0; u < s.policy_updates; ++u) update();
  }
  q_loss = mean_or_nan(q_loss, updates);
  policy_loss = mean_or_nan(policy_loss, updates);
  if (updates > 0) {
    runner_.check_finite("q_loss", q_loss);
    runner_.check_finite("policy_loss", policy_loss);
  }
  runner_.check_parameters("policy", *sac_->policy());
  runner_.check_parameters("critic", *sac_->critic());

  agents::IterationStats out;
  out.iteration = runner_.iteration() + 1;
  out.train_return = runner_.take_train_return();
  out.values = {{"model_loss", model_loss},
                {"model_val_mse", val_mse},
                {"model_epochs", epochs},
                {"rollout_length", static_cast<double>(k)},
                {"model_rows", static_cast<double>(rollouts_.buffer().size())},
                {"policy_loss", policy_loss},
                {"q_loss", q_loss},
                {"entropy_alpha", sac_->alpha()}};
  runner_.finish_iteration();
  out.env_steps = runner_.env_steps();
  return out;
}

agents::EvalResult Mbpo::evaluate(int episodes, uint64_t seed) {
  return runner_.evaluate(agents::acting(*sac_, true), episodes, seed);
}

agents::ClosedLoopView Mbpo::closed_loop_view() {
  auto v = agents::policy_closed_loop_view(*sac_, runner_.replay());
  // One combined member [1, B, n]: the elites' mean next state without noise (the `expectation`
  // propagation); its tangents come from double backward.
  auto model = model_.ptr();
  v.model = [model](const torch::Tensor& obs, const torch::Tensor& act) {
    const auto y = model->predict(obs, act, model->elites()).mean.mean(0);
    return (obs + y.narrow(-1, 0, model->obs_dim())).unsqueeze(0);
  };
  return v;
}

std::string Mbpo::fingerprint() const {
  const auto& spec = runner_.spec();
  const auto& c = settings_;
  return fmt::format("algo=mbpo env={} obs={} act={} sac={}x{} model={}x{}x{} elites={}", spec.name, spec.obs_dim,
                     spec.act_dim, c.sac.hidden_width, c.sac.hidden_layers, c.model.members, c.model.hidden,
                     c.model.layers, c.model.elites);
}

void Mbpo::save(torch::serialize::OutputArchive& archive) const {
  torch::serialize::OutputArchive runner, sac, model, model_opt, rollouts;
  runner_.save(runner);
  sac_->save(sac);
  model_->save(model);
  trainer_->optimizer().save(model_opt);
  rollouts_.save(rollouts);
  archive.write("runner", runner);
  archive.write("sac", sac);
  archive.write("model", model);
  archive.write("model_optim", model_opt);
  archive.write("rollouts", rollouts);
  archive.write("counters", torch::tensor({model_trainings_}));
}

void Mbpo::load(torch::serialize::InputArchive& archive) {
  torch::serialize::InputArchive runner, sac, model, model_opt, rollouts;
  torch::Tensor counters;
  archive.read("runner", runner);
  archive.read("sac", sac);
  archive.read("model", model);
  archive.read("model_optim", model_opt);
  archive.read("rollouts", rollouts);
  archive.read("counters", counters);
  if (counters.numel() != 1) throw Error("checkpoint: malformed MBPO counters");
  auto optim = trainer_->optimizer().read(model_opt, "model_optim");
  sac_->load(sac);
  runner_.load(runner);
  model_->load(model);
  trainer_->optimizer().commit(std::move(optim));
  rollouts_.load(rollouts);
  model_->eval();
  model_trainings_ = counters[0].item<int64_t>();
}

}  // namespace cdm::baselines
