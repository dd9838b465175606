#include "cdm/agents/off_policy_runner.h"

#include <cmath>

#include <fmt/format.h>

#include "cdm/agents/checkpoint_state.h"
#include "cdm/agents/divergence.h"
#include "cdm/core/stop_signals.h"
#include "envs/registry.h"

namespace cdm::agents {
namespace {

constexpr uint64_t kStreamEnv = 1, kStreamAgent = 2;

// Seeds LibTorch before anything else of the runner's owner is made.
const RunConfig& seeded(const RunConfig& run) {
  seed_torch(static_cast<uint64_t>(run.seed));
  return run;
}

}  // namespace

void OffPolicySchedule::visit(config::Visitor& v) {
  v.field("warmup_steps", warmup_steps, "env steps with uniformly random actions before learning starts",
          config::at_least(0));
  v.field("iteration_steps", iteration_steps, "env steps collected per iteration", config::at_least(1));
  v.field("updates_per_step", updates_per_step, "policy/critic updates after each collected env step",
          config::closed(0, 1000));
  v.field("policy_updates", policy_updates, "policy/critic updates at the end of each iteration",
          config::closed(0, 1000000));
  v.field("replay_capacity", replay_capacity, "real transitions kept in the replay buffer",
          config::closed(1, 100000000));
  v.renamed("eval_every", "eval.every");
  v.renamed("eval_episodes", "eval.episodes");
  v.renamed("checkpoint_every", "eval.checkpoint_every");
}

OffPolicyRunner::OffPolicyRunner(const RunConfig& run, const OffPolicySchedule& schedule)
    : env_options_(seeded(run).env),
      schedule_(schedule),
      total_steps_(run.steps),
      env_(envs::make_env(run.env)),
      replay_(env_->spec().obs_dim, env_->spec().act_dim, std::min(schedule.replay_capacity, run.steps)),
      rng_(derive_seed(static_cast<uint64_t>(run.seed), kStreamAgent)) {
  env_->seed(derive_seed(static_cast<uint64_t>(run.seed), kStreamEnv));
  const auto& spec = env_->spec();
  obs_.resize(static_cast<size_t>(spec.obs_dim));
  next_obs_.resize(obs_.size());
  action_.resize(static_cast<size_t>(spec.act_dim));
  env_->reset_into(obs_.data());
}

envs::StepInfo OffPolicyRunner::collect_step(const Policy& policy) {
  const auto& spec = env_->spec();
  if (env_steps_ < schedule_.warmup_steps) {
    for (int j = 0; j < spec.act_dim; ++j) action_[j] = rng_.uniform(spec.act_low[j], spec.act_high[j]);
  } else {
    policy(obs_.data(), action_.data());
    for (int j = 0; j < spec.act_dim; ++j) {
      if (!std::isfinite(action_[j])) {
        throw DivergenceError(fmt::format("the policy's action is not finite ({}) at env step {}, iteration {}",
                                          action_[j], env_steps_ + 1, iteration_ + 1));
      }
    }
  }
  const auto info = env_->step_into(action_.data(), next_obs_.data());
  replay_.add(obs_.data(), action_.data(), info.reward, next_obs_.data(), info.terminated);
  episode_return_ += info.reward;
  ++env_steps_;
  if (info.terminated || info.truncated) {
    finished_return_sum_ += episode_return_;
    ++finished_episodes_;
    episode_return_ = 0.0;
    env_->reset_into(obs_.data());
  } else {
    obs_.swap(next_obs_);
  }
  return info;
}

bool OffPolicyRunner::collect_iteration(const Policy& policy, int64_t ready_at,
                                        const std::function<void()>& after_step) {
  const auto more = [&] { return iteration_collected_ < schedule_.iteration_steps && env_steps_ < total_steps_; };
  while (more()) {
    collect_step(policy);
    ++iteration_collected_;
    if (env_steps_ >= ready_at && after_step) after_step();
    if (StopSignals::caught() != 0 && more()) return false;
  }
  return true;
}

IterationStats OffPolicyRunner::stop_iteration(std::vector<double> sums) {
  kept_sums_ = std::move(sums);
  IterationStats stats;
  stats.complete = false;
  stats.iteration = iteration_ + 1;
  stats.env_steps = env_steps_;
  return stats;
}

std::vector<double> OffPolicyRunner::kept_sums(size_t n) const {
  if (!in_iteration()) return std::vector<double>(n, 0.0);
  if (kept_sums_.size() != n) {
    throw Error(fmt::format("checkpoint: the iteration in progress kept {} sums; this algorithm keeps {}",
                            kept_sums_.size(), n));
  }
  return kept_sums_;
}

void OffPolicyRunner::finish_iteration() {
  ++iteration_;
  iteration_collected_ = 0;
  kept_sums_.clear();
}

double OffPolicyRunner::take_train_return() {
  const double r = finished_episodes_ > 0 ? finished_return_sum_ / finished_episodes_ : std::nan("");
  finished_return_sum_ = 0.0;
  finished_episodes_ = 0;
  return r;
}

EvalResult OffPolicyRunner::evaluate(const Policy& deterministic, int episodes, uint64_t seed,
                                     const std::function<void()>& episode_start) const {
  return evaluate_policy(env_options_, deterministic, episodes, seed, episode_start);
}

void OffPolicyRunner::check_finite(const char* what, double value) const {
  agents::check_finite(what, value, iteration_ + 1);
}

void OffPolicyRunner::check_parameters(const char* owner, const torch::nn::Module& module) const {
  agents::check_parameters(owner, module, iteration_ + 1);
}

void OffPolicyRunner::save(torch::serialize::OutputArchive& archive) const {
  archive.write("counters", torch::tensor({env_steps_, iteration_}));
  archive.write("rng", rng_state_to_tensor(rng_.state()));
  torch::serialize::OutputArchive replay;
  replay_.save(replay);
  archive.write("replay", replay);
  archive.write("env", env_snapshot_tensor(*env_));
  archive.write("obs", doubles_tensor(obs_));
  archive.write("episode", doubles_tensor({episode_return_, finished_return_sum_, static_cast<double>(finished_episodes_)}));
  if (in_iteration()) {
    archive.write("iteration_collected", torch::tensor({iteration_collected_}));
    archive.write("iteration_sums", doubles_tensor(kept_sums_));
  }
}

void OffPolicyRunner::load(torch::serialize::InputArchive& archive) {
  torch::Tensor counters, rng;
  torch::serialize::InputArchive replay;
  archive.read("counters", counters);
  archive.read("rng", rng);
  archive.read("replay", replay);
  if (counters.numel() != 2) throw Error("checkpoint: malformed runner counters");
  const auto rng_state = rng_state_from_tensor(rng);
  replay_.load(replay);
  env_steps_ = counters[0].item<int64_t>();
  iteration_ = counters[1].item<int64_t>();
  rng_.set_state(rng_state);
  torch::Tensor env, obs, episode;
  if (archive.try_read("env", env)) {
    archive.read("obs", obs);
    archive.read("episode", episode);
    restore_env_snapshot(*env_, env, "checkpoint: the environment's snapshot");
    obs_ = doubles_from_tensor(obs, obs_.size(), "checkpoint: the current observation");
    const auto e = doubles_from_tensor(episode, 3, "checkpoint: the episode's returns");
    episode_return_ = e[0];
    finished_return_sum_ = e[1];
    finished_episodes_ = count_from_double(e[2], "checkpoint: the finished episodes");
  } else {
    // A checkpoint without the episode in progress: collection restarts with a new episode.
    episode_return_ = finished_return_sum_ = 0.0;
    finished_episodes_ = 0;
    env_->reset_into(obs_.data());
  }
  torch::Tensor collected, sums;
  iteration_collected_ = 0;
  kept_sums_.clear();
  if (archive.try_read("iteration_collected", collected)) {
    archive.read("iteration_sums", sums);
    if (collected.numel() != 1 || collected.scalar_type() != torch::kLong) {
      throw Error("checkpoint: malformed iteration progress");
    }
    const int64_t n = collected.item<int64_t>();
    if (n < 1 || n >= schedule_.iteration_steps || n > env_steps_) {
      throw Error(fmt::format("checkpoint: the iteration in progress has {} env steps, outside 1..{}", n,
                              std::min(schedule_.iteration_steps - 1, env_steps_)));
    }
    iteration_collected_ = n;
    kept_sums_ = doubles_from_tensor(sums, static_cast<size_t>(sums.numel()), "checkpoint: the iteration's sums");
  }
}

}  // namespace cdm::agents
