#include "cdm/agents/on_policy_runner.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "cdm/agents/checkpoint_state.h"
#include "cdm/agents/divergence.h"
#include "cdm/agents/evaluation.h"
#include "cdm/core/random.h"
#include "envs/registry.h"

namespace cdm::agents {
namespace {

constexpr uint64_t kStreamEnv = 1;

// Seeds LibTorch, then makes `count` environments, each with its own seed stream.
std::vector<std::unique_ptr<envs::Env>> seeded_envs(const RunConfig& run, int count) {
  seed_torch(static_cast<uint64_t>(run.seed));
  const uint64_t base = derive_seed(static_cast<uint64_t>(run.seed), kStreamEnv);
  std::vector<std::unique_ptr<envs::Env>> envs;
  for (int i = 0; i < count; ++i) {
    envs.push_back(envs::make_env(run.env));
    envs.back()->seed(derive_seed(base, static_cast<uint64_t>(i)));
  }
  return envs;
}

}  // namespace

void OnPolicySchedule::visit(config::Visitor& v) {
  v.field("rollout_steps", rollout_steps, "env steps per iteration (rollout), over all environments",
          config::closed(1, 100000000));
  v.field("num_envs", num_envs, "environments stepped together (one batched policy call per step)",
          config::closed(1, 4096));
  v.field("normalize_obs", normalize_obs, "normalise observations by their running mean and std");
  v.field("normalize_reward", normalize_reward, "scale rewards by the running std of the discounted return");
  v.field("clip_obs", clip_obs, "clip of the normalised observations", config::positive());
  v.field("clip_reward", clip_reward, "clip of the scaled rewards", config::positive());
}

void OnPolicySchedule::validate() const {
  if (rollout_steps % num_envs != 0) {
    throw ConfigError(fmt::format("config keys 'schedule.rollout_steps' ({}) and 'schedule.num_envs' ({}): the "
                                  "rollout must be a multiple of the number of environments",
                                  rollout_steps, num_envs));
  }
}

OnPolicyRunner::OnPolicyRunner(const RunConfig& run, const OnPolicySchedule& schedule, double gamma,
                               torch::Device device)
    : env_options_(run.env),
      schedule_(schedule),
      gamma_(gamma),
      device_(device),
      total_steps_(run.steps),
      envs_(seeded_envs(run, schedule.num_envs)),
      obs_norm_(envs_.front()->spec().obs_dim, 1e-4, device),
      return_norm_(1, 1e-4) {
  schedule_.validate();
  const auto n = static_cast<size_t>(spec().obs_dim), N = envs_.size();
  obs_.resize(N * n);
  episode_return_.assign(N, 0.0);
  episode_cost_.assign(N, 0.0);
  discounted_return_.assign(N, 0.0);
  reset_episodes();
}

void OnPolicyRunner::reset_episodes() {
  const auto n = static_cast<size_t>(spec().obs_dim);
  for (size_t i = 0; i < envs_.size(); ++i) {
    envs_[i]->reset_into(obs_.data() + i * n);
    episode_return_[i] = episode_cost_[i] = discounted_return_[i] = 0.0;
  }
}

torch::Tensor OnPolicyRunner::normalized(const torch::Tensor& raw) const {
  if (!schedule_.normalize_obs) return raw;
  return obs_norm_.normalize(raw).clamp_(-schedule_.clip_obs, schedule_.clip_obs);
}

torch::Tensor OnPolicyRunner::normalize_obs(const torch::Tensor& raw) const { return normalized(raw); }

void OnPolicyRunner::to_native(const torch::Tensor& actions, std::vector<double>& out) const {
  const auto& s = spec();
  const auto a = actions.detach().to(torch::kCPU, torch::kDouble).contiguous();
  const int64_t rows = a.size(0), m = s.act_dim;
  out.resize(static_cast<size_t>(rows * m));
  const double* p = a.data_ptr<double>();
  for (int64_t i = 0; i < rows; ++i) {
    for (int64_t j = 0; j < m; ++j) {
      const double x = p[i * m + j];
      if (!std::isfinite(x)) {
        throw DivergenceError(fmt::format("the policy's action is not finite ({}) at env step {}, iteration {}", x,
                                          env_steps_ + 1, iteration_ + 1));
      }
      const double u = std::clamp(x, -1.0, 1.0);
      out[static_cast<size_t>(i * m + j)] = s.act_low[j] + 0.5 * (u + 1.0) * (s.act_high[j] - s.act_low[j]);
    }
  }
}

Rollout OnPolicyRunner::collect(const SamplingPolicy& policy) {
  const auto& s = spec();
  const int64_t N = static_cast<int64_t>(envs_.size()), n = s.obs_dim, m = s.act_dim;
  const int64_t remaining = total_steps_ - env_steps_;
  const int64_t T = std::max<int64_t>(1, std::min(schedule_.rollout_steps / N, (remaining + N - 1) / N));
  const auto f32 = torch::TensorOptions().dtype(torch::kFloat).device(device_);
  Rollout r;
  r.obs = torch::empty({T, N, n}, f32);
  r.next_obs = torch::empty({T, N, n}, f32);
  r.actions = torch::empty({T, N, m}, f32);
  r.log_probs = torch::empty({T, N}, f32);
  auto rewards = torch::empty({T, N}, torch::kDouble), costs = torch::empty({T, N}, torch::kDouble),
       terminated = torch::zeros({T, N}, torch::kDouble), ends = torch::zeros({T, N}, torch::kDouble);
  auto ra = rewards.accessor<double, 2>(), ca = costs.accessor<double, 2>(), ta = terminated.accessor<double, 2>(),
       ea = ends.accessor<double, 2>();
  std::vector<double> native, next(static_cast<size_t>(N * n));
  for (int64_t t = 0; t < T; ++t) {
    const auto raw = torch::from_blob(obs_.data(), {N, n}, torch::kDouble).to(f32);
    if (schedule_.normalize_obs) obs_norm_.update(raw);
    const auto obs = normalized(raw);
    auto [act, logp] = policy(obs);
    r.obs[t].copy_(obs);
    r.actions[t].copy_(act);
    r.log_probs[t].copy_(logp);
    to_native(act, native);
    for (int64_t i = 0; i < N; ++i) {
      double* o = next.data() + i * n;
      const auto info = envs_[static_cast<size_t>(i)]->step_into(native.data() + i * m, o);
      ra[t][i] = info.reward;
      ca[t][i] = info.cost;
      episode_return_[i] += info.reward;
      episode_cost_[i] += info.cost;
      discounted_return_[i] = discounted_return_[i] * gamma_ + info.reward;
      if (info.terminated) ta[t][i] = 1.0;
      if (info.terminated || info.truncated) ea[t][i] = 1.0;
    }
    env_steps_ += N;
    r.next_obs[t].copy_(normalized(torch::from_blob(next.data(), {N, n}, torch::kDouble).to(f32)));
    if (schedule_.normalize_reward) {
      return_norm_.update(torch::from_blob(discounted_return_.data(), {N, 1}, torch::kDouble));
      const double scale = std::sqrt(return_norm_.var_f64().item<double>() + 1e-8);
      for (int64_t i = 0; i < N; ++i) {
        ra[t][i] = std::clamp(ra[t][i] / scale, -schedule_.clip_reward, schedule_.clip_reward);
      }
    }
    for (int64_t i = 0; i < N; ++i) {
      double* cur = obs_.data() + i * n;
      if (ea[t][i] != 0.0) {
        finished_return_sum_ += episode_return_[i];
        finished_cost_sum_ += episode_cost_[i];
        finished_length_sum_ += envs_[static_cast<size_t>(i)]->elapsed_steps();
        ++finished_episodes_;
        episode_return_[i] = episode_cost_[i] = discounted_return_[i] = 0.0;
        envs_[static_cast<size_t>(i)]->reset_into(cur);
      } else {
        std::copy_n(next.data() + i * n, n, cur);
      }
    }
  }
  r.rewards = rewards.to(f32);
  r.costs = costs.to(f32);
  r.terminated = terminated.to(f32);
  r.episode_end = ends.to(f32);
  return r;
}

EvalResult OnPolicyRunner::evaluate(const MeanPolicy& policy, int episodes, uint64_t seed) const {
  const auto& s = spec();
  const auto f32 = torch::TensorOptions().dtype(torch::kFloat).device(device_);
  std::vector<double> native;
  return evaluate_policy(
      env_options_,
      [&](const double* obs, double* action) {
        torch::NoGradGuard no_grad;
        const auto o = normalized(torch::from_blob(const_cast<double*>(obs), {1, s.obs_dim}, torch::kDouble).to(f32));
        to_native(policy(o), native);
        std::copy(native.begin(), native.end(), action);
      },
      episodes, seed);
}

OnPolicyRunner::TrainEpisodes OnPolicyRunner::take_train_episodes() {
  const double nan = std::nan("");
  TrainEpisodes t{nan, nan, nan, finished_episodes_};
  if (finished_episodes_ > 0) {
    t.mean_return = finished_return_sum_ / finished_episodes_;
    t.mean_cost = finished_cost_sum_ / finished_episodes_;
    t.mean_length = finished_length_sum_ / finished_episodes_;
  }
  finished_return_sum_ = finished_cost_sum_ = finished_length_sum_ = 0.0;
  finished_episodes_ = 0;
  return t;
}

void OnPolicyRunner::check_finite(const char* what, double value) const {
  agents::check_finite(what, value, iteration_ + 1);
}

void OnPolicyRunner::check_parameters(const char* owner, const torch::nn::Module& module) const {
  agents::check_parameters(owner, module, iteration_ + 1);
}

void OnPolicyRunner::save(torch::serialize::OutputArchive& archive) const {
  archive.write("counters", torch::tensor({env_steps_, iteration_}));
  torch::serialize::OutputArchive obs_norm, return_norm;
  obs_norm_.save(obs_norm);
  return_norm_.save(return_norm);
  archive.write("obs_norm", obs_norm);
  archive.write("return_norm", return_norm);
  for (size_t i = 0; i < envs_.size(); ++i) archive.write(fmt::format("env{}", i), env_snapshot_tensor(*envs_[i]));
  archive.write("obs", doubles_tensor(obs_));
  archive.write("episode_return", doubles_tensor(episode_return_));
  archive.write("episode_cost", doubles_tensor(episode_cost_));
  archive.write("discounted_return", doubles_tensor(discounted_return_));
  archive.write("finished", doubles_tensor({finished_return_sum_, finished_cost_sum_, static_cast<double>(finished_episodes_)}));
  archive.write("finished_length", doubles_tensor({finished_length_sum_}));
}

void OnPolicyRunner::load(torch::serialize::InputArchive& archive) {
  torch::Tensor counters;
  torch::serialize::InputArchive obs_norm, return_norm;
  archive.read("counters", counters);
  archive.read("obs_norm", obs_norm);
  archive.read("return_norm", return_norm);
  if (counters.numel() != 2) throw Error("checkpoint: malformed on-policy runner counters");
  obs_norm_.load(obs_norm);
  return_norm_.load(return_norm);
  env_steps_ = counters[0].item<int64_t>();
  iteration_ = counters[1].item<int64_t>();
  torch::Tensor env0;
  if (!archive.try_read("env0", env0)) {
    // A checkpoint without the episodes in progress: every environment starts a new one.
    finished_return_sum_ = finished_cost_sum_ = finished_length_sum_ = 0.0;
    finished_episodes_ = 0;
    reset_episodes();
    return;
  }
  const size_t N = envs_.size();
  for (size_t i = 0; i < N; ++i) {
    torch::Tensor env;
    if (i == 0) {
      env = env0;
    } else if (!archive.try_read(fmt::format("env{}", i), env)) {
      throw Error(fmt::format("checkpoint: holds fewer environments than schedule.num_envs ({})", N));
    }
    restore_env_snapshot(*envs_[i], env, fmt::format("checkpoint: the snapshot of environment {}", i));
  }
  torch::Tensor obs, ret, cost, disc, finished;
  archive.read("obs", obs);
  archive.read("episode_return", ret);
  archive.read("episode_cost", cost);
  archive.read("discounted_return", disc);
  archive.read("finished", finished);
  obs_ = doubles_from_tensor(obs, obs_.size(), "checkpoint: the current observations");
  episode_return_ = doubles_from_tensor(ret, N, "checkpoint: the episodes' returns");
  episode_cost_ = doubles_from_tensor(cost, N, "checkpoint: the episodes' costs");
  discounted_return_ = doubles_from_tensor(disc, N, "checkpoint: the episodes' discounted returns");
  const auto f = doubles_from_tensor(finished, 3, "checkpoint: the finished episodes' sums");
  finished_return_sum_ = f[0];
  finished_cost_sum_ = f[1];
  finished_episodes_ = count_from_double(f[2], "checkpoint: the finished episodes");
  // An older checkpoint does not record the finished episodes' lengths: their mean is unknown (NaN).
  torch::Tensor length;
  if (archive.try_read("finished_length", length)) {
    finished_length_sum_ = doubles_from_tensor(length, 1, "checkpoint: the finished episodes' lengths").front();
  } else {
    finished_length_sum_ = finished_episodes_ > 0 ? std::nan("") : 0.0;
  }
}

}  // namespace cdm::agents
