#pragma once
// The part of every on-policy algorithm (PPO, CPO) that meets the environment: `num_envs`
// environments stepped together so that the policy sees one [N, n] batch per step, rollouts of
// `rollout_steps` env steps per iteration, running observation normalisation and reward scaling
// (by the running std of the discounted return, as Gymnasium's NormalizeObservation and
// NormalizeReward), the episode bookkeeping of returns and costs, evaluation with the frozen
// statistics, and checkpoint state.
//
// The policy acts in its own space: actions are clipped to [−1, 1] and mapped affinely onto the
// action box; the rollout keeps the unclipped actions (their log-densities are the policy's).

#include <cstdint>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include "cdm/agents/algorithm.h"
#include "cdm/agents/run_config.h"
#include "cdm/core/config.h"
#include "cdm/data/normalizer.h"
#include "envs/env.h"

namespace cdm::agents {

// Config section `schedule` of the on-policy algorithms. Fields are documented in visit().
struct OnPolicySchedule : config::Section {
  int64_t rollout_steps = 2048;
  int num_envs = 1;
  bool normalize_obs = true;
  bool normalize_reward = true;
  double clip_obs = 10.0;
  double clip_reward = 10.0;
  void visit(config::Visitor& v) override;
  void validate() const override;
};

// One iteration's experience, [T, N] per step and environment (T = rollout_steps / num_envs, less in
// the run's last iteration), float32 on the runner's device.
struct Rollout {
  torch::Tensor obs;          // [T, N, n] normalised observations the policy acted on
  torch::Tensor next_obs;     // [T, N, n] normalised next observations (a truncated episode's final one)
  torch::Tensor actions;      // [T, N, m] unclipped actions in the policy's space
  torch::Tensor log_probs;    // [T, N] their log-densities when sampled
  torch::Tensor rewards;      // [T, N] rewards (scaled when normalize_reward)
  torch::Tensor costs;        // [T, N] costs (0 without env.cost; never scaled)
  torch::Tensor terminated;   // [T, N] 1 where the task ended
  torch::Tensor episode_end;  // [T, N] 1 where the episode ended (terminated or truncated)
  int64_t steps() const { return rewards.defined() ? rewards.numel() : 0; }
};

class OnPolicyRunner {
 public:
  // Actions [N, m] (policy space) and their log-densities [N] for normalised observations [N, n].
  using SamplingPolicy = std::function<std::pair<torch::Tensor, torch::Tensor>(const torch::Tensor& obs)>;
  // Deterministic actions [B, m] (policy space) for normalised observations [B, n].
  using MeanPolicy = std::function<torch::Tensor(const torch::Tensor& obs)>;

  // Seeds LibTorch's generator with the run's seed, makes num_envs environments (each its own seed
  // stream) and resets them. `gamma` is the discount of the reward scaling's return.
  OnPolicyRunner(const RunConfig& run, const OnPolicySchedule& schedule, double gamma, torch::Device device);

  // Collects one rollout with `policy` (a non-finite action is a DivergenceError naming the step).
  Rollout collect(const SamplingPolicy& policy);
  // Returns and costs of `policy` over fresh environments seeded by `seed`, normalised with the
  // current statistics. Changes no state.
  EvalResult evaluate(const MeanPolicy& policy, int episodes, uint64_t seed) const;
  // Normalised observations [B, n] of raw ones, with the current statistics (identity when off).
  torch::Tensor normalize_obs(const torch::Tensor& raw) const;

  // The training episodes finished since the last call: their number and mean return, summed cost
  // and length (NaN when none finished).
  struct TrainEpisodes {
    double mean_return;
    double mean_cost;
    double mean_length;
    int count;
  };
  TrainEpisodes take_train_episodes();
  void finish_iteration() { ++iteration_; }

  void check_finite(const char* what, double value) const;
  void check_parameters(const char* owner, const torch::nn::Module& module) const;

  int64_t env_steps() const { return env_steps_; }
  int64_t iteration() const { return iteration_; }
  const envs::EnvSpec& spec() const { return envs_.front()->spec(); }
  const OnPolicySchedule& schedule() const { return schedule_; }
  torch::Device device() const { return device_; }
  const data::RunningNormalizer& obs_normalizer() const { return obs_norm_; }

  // Counters, normalisers and the episodes in progress (each environment's snapshot, the current
  // observations, the returns and costs so far): collection after load() goes on as it would have.
  // A checkpoint without the episodes (written before they were stored) starts new ones.
  void save(torch::serialize::OutputArchive& archive) const;
  void load(torch::serialize::InputArchive& archive);

 private:
  // Policy-space actions [N, m] → native actions in the box, written row by row to `out`.
  void to_native(const torch::Tensor& actions, std::vector<double>& out) const;
  torch::Tensor normalized(const torch::Tensor& raw) const;
  void reset_episodes();

  envs::EnvOptions env_options_;
  OnPolicySchedule schedule_;
  double gamma_;
  torch::Device device_;
  int64_t total_steps_;
  std::vector<std::unique_ptr<envs::Env>> envs_;
  data::RunningNormalizer obs_norm_, return_norm_;
  std::vector<double> obs_;             // [N·n] raw current observations
  std::vector<double> episode_return_, episode_cost_, discounted_return_;
  double finished_return_sum_ = 0.0, finished_cost_sum_ = 0.0, finished_length_sum_ = 0.0;
  int finished_episodes_ = 0;
  int64_t env_steps_ = 0, iteration_ = 0;
};

}  // namespace cdm::agents
