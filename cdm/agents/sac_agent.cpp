#include "cdm/agents/sac_agent.h"

#include <cmath>

#include <fmt/format.h>

namespace cdm::agents {

SacSettings::SacSettings() { schedule.updates_per_step = 1; }

void SacSettings::visit(config::Visitor& v) {
  v.section("schedule", schedule, "data collection and update schedule");
  v.section("sac", sac, "SAC learner of the policy and critics");
}

OffPolicyRunner::Policy acting(SacLearner& learner, bool deterministic) {
  return [&learner, deterministic](const double* obs, double* action) { learner.act(obs, action, deterministic); };
}

ClosedLoopView policy_closed_loop_view(SacLearner& learner, const data::ReplayBuffer& replay) {
  ClosedLoopView v;
  auto policy = learner.policy().ptr();
  v.policy = [policy](const torch::Tensor& x) { return policy->mean_action(x); };
  v.policy_tangent = [policy](const torch::Tensor& x, const torch::Tensor& dx) {
    return policy->mean_action_tangent(x, dx);
  };
  v.states = replay.stored().obs;
  return v;
}

SacAgent::SacAgent(const RunConfig& config, torch::Device device)
    : settings_(config.settings<SacSettings>()), device_(device), runner_(config, settings_.schedule) {
  const auto& spec = runner_.spec();
  sac_ = std::make_unique<SacLearner>(spec.obs_dim, spec.act_dim, spec.act_low, spec.act_high, settings_.sac, device_);
}

std::vector<std::string> SacAgent::stat_columns() const { return {"policy_loss", "q_loss", "entropy_alpha"}; }

IterationStats SacAgent::iterate() {
  const int64_t ready_at = runner_.ready_at(settings_.sac.batch_size);
  // Sums over the iteration's updates: zeros, or where a stop part-way left them.
  auto sums = runner_.kept_sums(3);
  double &q_loss = sums[0], &policy_loss = sums[1], &count = sums[2];
  auto update = [&] {
    const auto s = sac_->update(runner_.replay().sample(settings_.sac.batch_size, runner_.rng(), device_));
    q_loss += s.q_loss.item<double>();
    policy_loss += s.policy_loss.item<double>();
    ++count;
  };
  if (!runner_.collect_iteration(acting(*sac_, false), ready_at, [&] {
        for (int u = 0; u < settings_.schedule.updates_per_step; ++u) update();
      })) {
    return runner_.stop_iteration(sums);
  }
  if (runner_.env_steps() >= ready_at) {
    for (int u = 0; u < settings_.schedule.policy_updates; ++u) update();
  }
  IterationStats stats;
  stats.iteration = runner_.iteration() + 1;
  stats.train_return = runner_.take_train_return();
  const double nan = std::nan("");
  q_loss = count > 0 ? q_loss / count : nan;
  policy_loss = count > 0 ? policy_loss / count : nan;
  if (count > 0) {
    runner_.check_finite("q_loss", q_loss);
    runner_.check_finite("policy_loss", policy_loss);
  }
  runner_.check_parameters("policy", *sac_->policy());
  runner_.check_parameters("critic", *sac_->critic());
  stats.values = {{"policy_loss", policy_loss}, {"q_loss", q_loss}, {"entropy_alpha", sac_->alpha()}};
  runner_.finish_iteration();
  stats.env_steps = runner_.env_steps();
  return stats;
}

EvalResult SacAgent::evaluate(int episodes, uint64_t seed) {
  return runner_.evaluate(acting(*sac_, true), episodes, seed);
}

ClosedLoopView SacAgent::closed_loop_view() { return policy_closed_loop_view(*sac_, runner_.replay()); }

std::string SacAgent::fingerprint() const {
  const auto& spec = runner_.spec();
  return fmt::format("algo=sac env={} obs={} act={} sac={}x{}", spec.name, spec.obs_dim, spec.act_dim,
                     settings_.sac.hidden_width, settings_.sac.hidden_layers);
}

void SacAgent::save(torch::serialize::OutputArchive& archive) const {
  torch::serialize::OutputArchive runner, sac;
  runner_.save(runner);
  sac_->save(sac);
  archive.write("runner", runner);
  archive.write("sac", sac);
}

void SacAgent::load(torch::serialize::InputArchive& archive) {
  torch::serialize::InputArchive runner, sac;
  archive.read("runner", runner);
  archive.read("sac", sac);
  sac_->load(sac);
  runner_.load(runner);
}

}  // namespace cdm::agents
