#pragma once
// Short model rollouts, as MBPO makes them: H-step rollouts of a policy through a learned dynamics
// model from start states drawn from the real replay buffer, scored with the environment's batched
// reward and termination, kept in a model buffer (a ring of the last few refreshes), and the
// real/model batch mixer of the policy updates. MBPO and CDM train on it; PETS plans with the same
// model calls.

#include <cstdint>
#include <functional>
#include <utility>

#include <torch/torch.h>

#include "cdm/core/random.h"
#include "cdm/data/batch.h"
#include "cdm/data/replay_buffer.h"

namespace cdm::models {

// Actions [B, m] of observations [B, n] (the rollout policy, usually stochastic).
using RolloutPolicy = std::function<torch::Tensor(const torch::Tensor& obs)>;
// Next observations [B, n] of (obs [B, n], act [B, m]), sampled from the model.
using RolloutModel = std::function<torch::Tensor(const torch::Tensor& obs, const torch::Tensor& act)>;
// The environment's batched reward [B] of (obs, act, next_obs) and termination (bool [B]) of next_obs.
using RewardFunction =
    std::function<torch::Tensor(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& next_obs)>;
using TerminationFunction = std::function<torch::Tensor(const torch::Tensor& next_obs)>;
// One model step that predicts the reward too: {next observations [B, n], rewards [B]}.
using RolloutStep = std::function<std::pair<torch::Tensor, torch::Tensor>(const torch::Tensor& obs,
                                                                          const torch::Tensor& act)>;

class ModelRollouts {
 public:
  // A model buffer of `capacity` transitions (e.g. start states × H × the refreshes kept).
  ModelRollouts(int64_t obs_dim, int64_t act_dim, int64_t capacity);

  // `starts` start states sampled uniformly (with `rng`) from `real`, rolled `horizon` steps: each
  // step's transitions are added to the model buffer and rollouts whose step terminated stop.
  // Nothing happens when `starts` is 0 or `real` is empty. No gradient.
  void refresh(const data::ReplayBuffer& real, int64_t starts, int horizon, const RolloutPolicy& policy,
               const RolloutModel& model, const RewardFunction& reward, const TerminationFunction& terminated,
               Rng& rng, const torch::Device& device);
  // The same with a model that predicts the reward (MBPO's).
  void refresh(const data::ReplayBuffer& real, int64_t starts, int horizon, const RolloutPolicy& policy,
               const RolloutStep& step, const TerminationFunction& terminated, Rng& rng,
               const torch::Device& device);
  // A buffer of `capacity` transitions holding the newest min(size, capacity) of the current ones
  // (MBPO sizes its model buffer by the rollout length).
  void resize(int64_t capacity);

  // A [B]-batch for a policy update: round(real_ratio·B) real transitions followed by model ones
  // (only real ones while the model buffer is empty); the model rows are drawn from `rng` first.
  data::Batch mixed_batch(const data::ReplayBuffer& real, int64_t batch_size, double real_ratio, Rng& rng,
                          const torch::Device& device) const;

  data::ReplayBuffer& buffer() { return buffer_; }
  const data::ReplayBuffer& buffer() const { return buffer_; }

  void save(torch::serialize::OutputArchive& archive) const { buffer_.save(archive); }
  void load(torch::serialize::InputArchive& archive) { buffer_.load(archive); }

 private:
  data::ReplayBuffer buffer_;
};

}  // namespace cdm::models
