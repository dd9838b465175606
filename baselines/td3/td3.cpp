#include "baselines/td3/td3.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace cdm::baselines {

Td3Settings::Td3Settings() { schedule.updates_per_step = 1; }

void Td3Settings::visit(config::Visitor& v) {
  v.section("schedule", schedule, "data collection and update schedule");
  v.section("td3", td3, "TD3 learner of the deterministic actor and the twin critics");
}

Td3::Td3(const agents::RunConfig& config, torch::Device device)
    : settings_(config.settings<Td3Settings>()), device_(device), runner_(config, settings_.schedule) {
  const auto& spec = runner_.spec();
  td3_ = std::make_unique<Td3Learner>(spec.obs_dim, spec.act_dim, spec.act_low, spec.act_high, settings_.td3, device_);
}

std::vector<std::string> Td3::stat_columns() const { return {"policy_loss", "q_loss"}; }

void Td3::explore(const double* obs, double* action) {
  td3_->act(obs, action);
  const auto& spec = runner_.spec();
  for (int j = 0; j < spec.act_dim; ++j) {
    const double half = 0.5 * (spec.act_high[j] - spec.act_low[j]);
    action[j] = std::clamp(action[j] + settings_.td3.exploration_noise * half * runner_.rng().normal(),
                           spec.act_low[j], spec.act_high[j]);
  }
}

agents::IterationStats Td3::iterate() {
  const int64_t ready_at = runner_.ready_at(settings_.td3.batch_size);
  // Sums over the iteration's updates: zeros, or where a stop part-way left them.
  auto sums = runner_.kept_sums(4);
  double &q_loss = sums[0], &policy_loss = sums[1], &count = sums[2], &actor_steps = sums[3];
  auto update = [&] {
    const auto s = td3_->update(runner_.replay().sample(settings_.td3.batch_size, runner_.rng(), device_));
    q_loss += s.q_loss.item<double>();
    ++count;
    if (s.actor_stepped) {
      policy_loss += s.policy_loss.item<double>();
      ++actor_steps;
    }
  };
  if (!runner_.collect_iteration([this](const double* o, double* a) { explore(o, a); }, ready_at, [&] {
        for (int u = 0; u < settings_.schedule.updates_per_step; ++u) update();
      })) {
    return runner_.stop_iteration(sums);
  }
  if (runner_.env_steps() >= ready_at) {
    for (int u = 0; u < settings_.schedule.policy_updates; ++u) update();
  }
  agents::IterationStats stats;
  stats.iteration = runner_.iteration() + 1;
  stats.train_return = runner_.take_train_return();
  const double nan = std::nan("");
  q_loss = count > 0 ? q_loss / count : nan;
  policy_loss = actor_steps > 0 ? policy_loss / actor_steps : nan;
  if (count > 0) runner_.check_finite("q_loss", q_loss);
  if (actor_steps > 0) runner_.check_finite("policy_loss", policy_loss);
  runner_.check_parameters("actor", *td3_->actor());
  runner_.check_parameters("critic", *td3_->critic());
  stats.values = {{"policy_loss", policy_loss}, {"q_loss", q_loss}};
  runner_.finish_iteration();
  stats.env_steps = runner_.env_steps();
  return stats;
}

agents::EvalResult Td3::evaluate(int episodes, uint64_t seed) {
  return runner_.evaluate([this](const double* o, double* a) { td3_->act(o, a); }, episodes, seed);
}

agents::ClosedLoopView Td3::closed_loop_view() {
  agents::ClosedLoopView v;
  auto* learner = td3_.get();
  v.policy = [learner](const torch::Tensor& x) { return learner->act(x); };
  v.states = runner_.replay().stored().obs;
  return v;
}

std::string Td3::fingerprint() const {
  const auto& spec = runner_.spec();
  return fmt::format("algo=td3 env={} obs={} act={} td3={}x{}", spec.name, spec.obs_dim, spec.act_dim,
                     settings_.td3.hidden_width, settings_.td3.hidden_layers);
}

void Td3::save(torch::serialize::OutputArchive& archive) const {
  torch::serialize::OutputArchive runner, td3;
  runner_.save(runner);
  td3_->save(td3);
  archive.write("runner", runner);
  archive.write("td3", td3);
}

void Td3::load(torch::serialize::InputArchive& archive) {
  torch::serialize::InputArchive runner, td3;
  archive.read("runner", runner);
  archive.read("td3", td3);
  td3_->load(td3);
  runner_.load(runner);
}

}  // namespace cdm::baselines
