#pragma once
// TD3 learner (Fujimoto, van Hoof, Meger 2018): a deterministic tanh actor, twin critics with
// Polyak-averaged targets, target policy smoothing (clipped Gaussian noise on the target action)
// and delayed actor and target updates.

#include <cstdint>
#include <memory>
#include <vector>

#include <torch/torch.h>

#include "cdm/core/config.h"
#include "cdm/data/batch.h"
#include "cdm/models/twin_q.h"
#include "cdm/nn/adam.h"

namespace cdm::baselines {

// Hyper-parameters of TD3 (config section `td3`); defaults from the TD3 paper and its code
// (sfujim/TD3 TD3.py: 2 × 256 ReLU, Adam 3e-4; main.py: batch_size 256, discount 0.99, tau 0.005,
// expl_noise 0.1, policy_noise 0.2, noise_clip 0.5, policy_freq 2; docs/algorithms.md). Noise
// scales are fractions of the action box's half-width.
struct Td3Config : config::Section {
  int hidden_width = 256;
  int hidden_layers = 2;
  double lr = 3e-4;
  double gamma = 0.99;
  double tau = 0.005;
  int batch_size = 256;
  double exploration_noise = 0.1;
  double policy_noise = 0.2;
  double noise_clip = 0.5;
  int policy_delay = 2;
  void visit(config::Visitor& v) override;
};

// a = c + s·tanh(MLP(obs)), c and s the centre and half-width of the action box.
class DeterministicActorImpl : public torch::nn::Module {
 public:
  DeterministicActorImpl(int64_t obs_dim, int64_t act_dim, const std::vector<int64_t>& hidden,
                         const std::vector<double>& act_low, const std::vector<double>& act_high);
  torch::Tensor forward(const torch::Tensor& obs);
  torch::Tensor scale, center;  // buffers [m]

 private:
  torch::nn::Sequential net_{nullptr};
};
TORCH_MODULE(DeterministicActor);

// Target-smoothing noise: N(0, sigma²) per entry, clipped to [−clip, clip]; drawn from LibTorch's
// generator with the options of `like`.
torch::Tensor smoothing_noise(const torch::Tensor& like, double sigma, double clip);

// Diagnostics of one update (detached 0-dim tensors; policy_loss is NaN when the actor did not step).
struct Td3Stats {
  torch::Tensor q_loss;       // MSE(Q1, y) + MSE(Q2, y)
  torch::Tensor policy_loss;  // −E[Q1(s, μ(s))]
  bool actor_stepped = false;
};

class Td3Learner {
 public:
  Td3Learner(int64_t obs_dim, int64_t act_dim, const std::vector<double>& act_low,
             const std::vector<double>& act_high, const Td3Config& config, torch::Device device);
  ~Td3Learner();

  // One critic step against y = r + γ(1 − d)·min_i Q̄_i(s', clip(μ̄(s') + ε)), ε the clipped smoothing
  // noise scaled by the box half-width; every policy_delay-th update also an actor step on
  // −Q1(s, μ(s)) and Polyak updates of the target actor and critics.
  Td3Stats update(const data::Batch& batch);

  // The target actions of `next_obs`: μ̄(s') plus smoothing noise, clipped to the action box.
  torch::Tensor target_actions(const torch::Tensor& next_obs);
  // μ(obs) for a batch [B, n] (no gradient).
  torch::Tensor act(const torch::Tensor& obs);
  // One observation → the deterministic action (act_dim values).
  void act(const double* obs, double* action);

  void save(torch::serialize::OutputArchive& archive) const;
  // Different sizes or a malformed archive throw cdm::Error before any state is changed.
  void load(torch::serialize::InputArchive& archive);

  DeterministicActor& actor() { return actor_; }
  models::TwinQ& critic() { return critic_; }
  const Td3Config& config() const { return config_; }
  int64_t updates() const { return updates_; }
  // Half-widths of the action box, [m] on the device.
  const torch::Tensor& action_scale() const { return actor_->scale; }

 private:
  int64_t obs_dim_, act_dim_;
  Td3Config config_;
  torch::Device device_;
  DeterministicActor actor_{nullptr}, target_actor_{nullptr};
  models::TwinQ critic_{nullptr}, target_critic_{nullptr};
  std::vector<torch::Tensor> actor_params_, critic_params_, target_actor_params_, target_critic_params_;
  std::unique_ptr<nn::Adam> actor_opt_, critic_opt_;
  int64_t updates_ = 0;
  torch::Tensor low_, high_;  // [m]
};

}  // namespace cdm::baselines
