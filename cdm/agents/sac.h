#pragma once
// Soft actor-critic learner (Haarnoja et al. 2018, with learned temperature): tanh-Gaussian
// policy, twin Q critic with Polyak-averaged targets, learned log α. Shared by CDM, MBPO and SAC.

#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

#include <torch/torch.h>

#include "cdm/core/config.h"
#include "cdm/data/batch.h"
#include "cdm/models/gaussian_policy.h"
#include "cdm/models/twin_q.h"
#include "cdm/nn/adam.h"

namespace cdm::agents {

class SacDirectGradients;

// Hyper-parameters of the SAC learner (config section `sac`); defaults from the paper
// (Section 7.1.3) and the common SAC settings (Haarnoja et al. 2018; docs/algorithms.md).
// Fields are documented once, in visit() (`cdm config --markdown`).
struct SacConfig : config::Section {
  int hidden_width = 256;
  int hidden_layers = 2;
  double lr = 3e-4;
  double gamma = 0.99;
  double tau = 0.005;
  int batch_size = 256;
  double init_alpha = 1.0;
  bool learn_alpha = true;
  bool target_entropy_auto = true;
  double target_entropy = -1.0;
  double grad_clip = 0.0;
  double log_std_min = -20.0;
  double log_std_max = 2.0;
  bool direct_gradients = true;

  void visit(config::Visitor& v) override;
  void validate() const override;
};

// Diagnostics of one update: detached 0-dim tensors on the learner's device, so that reading them
// (`.item<double>()`) and synchronising is the caller's choice.
struct SacStats {
  torch::Tensor q_loss;       // MSE(Q1, y) + MSE(Q2, y) against the soft Bellman target y
  torch::Tensor policy_loss;  // E[α·log π(a|s) − min_i Q_i(s, a)], without the extra loss
  torch::Tensor alpha;        // α used in this update (before its own step)
  torch::Tensor entropy;      // −E[log π(a|s)] of the actor step's actions
  torch::Tensor extra_loss;   // value of the extra policy loss (0 when none was given)
};

// The extra term added to the actor loss, e.g. CDM's β_stab · contraction energy of the closed
// loop. Called once per update with the policy and the batch's observations.
using ExtraPolicyLoss = std::function<torch::Tensor(models::GaussianPolicy&, const torch::Tensor& obs)>;

class SacLearner {
 public:
  // Learner for obs_dim observations and act_dim actions in the box [act_low, act_high] (native
  // units; empty vectors mean [−1, 1]), on `device`. Initial weights come from LibTorch's generator.
  SacLearner(int64_t obs_dim, int64_t act_dim, const std::vector<double>& act_low,
             const std::vector<double>& act_high, const SacConfig& config, torch::Device device);
  ~SacLearner();
  SacLearner(SacLearner&&) noexcept;
  SacLearner& operator=(SacLearner&&) noexcept;

  // One critic step (soft Bellman target from the target critics), one actor step (plus
  // `extra_policy_loss`, whose gradient is added before the step), one temperature step (when
  // learned) and one Polyak update of the target critics. The batch is [B]-shaped on the device.
  // The gradients of the last step stay in each parameter's .grad until the next update. On float32
  // CPU networks with `direct_gradients` on, the two steps' gradients come from SacDirectGradients
  // (no autograd) and only the extra loss's from autograd; otherwise all from autograd. Both draw the
  // same random numbers in the same order.
  SacStats update(const data::Batch& batch, const ExtraPolicyLoss& extra_policy_loss = {});

  // Actions [B, m] (native units) for observations [B, n] on the device: a sample, or the mean
  // action when `deterministic`. No gradient.
  torch::Tensor act(const torch::Tensor& obs, bool deterministic);
  // One observation (obs_dim values) → one action (act_dim values written to `action`).
  void act(const double* obs, double* action, bool deterministic);
  // One observation → one action, allocating the result.
  std::vector<double> act(const std::vector<double>& obs, bool deterministic);

  // Writes sizes, networks, target networks, optimiser states, log α and the update count.
  void save(torch::serialize::OutputArchive& archive) const;
  // Reads what save() wrote. Different sizes or a malformed archive throw cdm::Error before any
  // state is changed.
  void load(torch::serialize::InputArchive& archive);

  models::GaussianPolicy& policy() { return policy_; }
  models::TwinQ& critic() { return critic_; }
  models::TwinQ& target_critic() { return target_critic_; }
  // log α, a [1] tensor that requires grad.
  const torch::Tensor& log_alpha() const { return log_alpha_; }
  // Current α.
  double alpha() const;
  double target_entropy() const { return target_entropy_; }
  const SacConfig& config() const { return config_; }
  torch::Device device() const { return device_; }
  int64_t obs_dim() const { return obs_dim_; }
  int64_t act_dim() const { return act_dim_; }
  // Updates done so far.
  int64_t updates() const { return updates_; }

 private:
  void check_batch(const data::Batch& b) const;

  int64_t obs_dim_, act_dim_;
  SacConfig config_;
  torch::Device device_;
  double target_entropy_;
  models::GaussianPolicy policy_{nullptr};
  models::TwinQ critic_{nullptr}, target_critic_{nullptr};
  torch::Tensor log_alpha_;
  std::vector<torch::Tensor> policy_params_, critic_params_, target_params_;
  std::unique_ptr<nn::Adam> actor_opt_, critic_opt_, alpha_opt_;
  std::unique_ptr<SacDirectGradients> direct_;  // null where it does not apply
  int64_t updates_ = 0;
};

}  // namespace cdm::agents
