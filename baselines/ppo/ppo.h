#pragma once
// PPO (Schulman et al. 2017) with the clipped surrogate, as in its common implementations (SB3,
// CleanRL; settings in docs/algorithms.md): rollouts of `schedule.rollout_steps` env steps from the
// on-policy runner (observation normalisation, reward scaling), GAE(λ) advantages normalised per
// minibatch, `epochs` passes of `minibatches` minibatches over the rollout, loss = clipped surrogate
// + value_coef·MSE(V, return) − entropy_coef·entropy, one Adam over the policy and the value network
// with the global gradient norm clipped, a Gaussian policy with state-independent log-std.
// `--algo ppo`.

#include <memory>
#include <string>
#include <vector>

#include "cdm/agents/algorithm.h"
#include "cdm/agents/on_policy_runner.h"
#include "cdm/agents/run_config.h"
#include "cdm/models/diagonal_gaussian_policy.h"
#include "cdm/nn/adam.h"

namespace cdm::baselines {

// Config section `ppo`. Fields are documented in visit().
struct PpoConfig : config::Section {
  int hidden_width = 64;
  int hidden_layers = 2;
  double lr = 3e-4;
  bool anneal_lr = false;
  double gamma = 0.99;
  double gae_lambda = 0.95;
  double clip = 0.2;
  int epochs = 10;
  int minibatches = 32;
  double entropy_coef = 0.0;
  double value_coef = 0.5;
  double max_grad_norm = 0.5;
  double init_log_std = 0.0;
  double target_kl = 0.0;
  void visit(config::Visitor& v) override;
};

// Sections `schedule` (the on-policy runner) and `ppo`.
struct PpoSettings : agents::AlgorithmSettingsOf<PpoSettings> {
  agents::OnPolicySchedule schedule;
  PpoConfig ppo;
  void visit(config::Visitor& v) override;
};

// The clipped surrogate loss −mean(min(ρ·A, clip(ρ, 1 − ε, 1 + ε)·A)), ρ = exp(log_prob − old_log_prob).
// Its gradient in log_prob is zero for the rows where the clipped term is the minimum and ρ is
// outside [1 − ε, 1 + ε].
torch::Tensor ppo_clip_loss(const torch::Tensor& log_prob, const torch::Tensor& old_log_prob,
                            const torch::Tensor& advantages, double clip);

class Ppo : public agents::Algorithm {
 public:
  Ppo(const agents::RunConfig& config, torch::Device device);

  std::string name() const override { return "ppo"; }
  const envs::EnvSpec& env_spec() const override { return runner_.spec(); }
  std::vector<std::string> stat_columns() const override;
  agents::IterationStats iterate() override;
  agents::EvalResult evaluate(int episodes, uint64_t seed) override;
  int64_t env_steps() const override { return runner_.env_steps(); }
  int64_t iteration() const override { return runner_.iteration(); }
  std::string fingerprint() const override;
  void save(torch::serialize::OutputArchive& archive) const override;
  void load(torch::serialize::InputArchive& archive) override;

  models::DiagonalGaussianPolicy& policy() { return policy_; }
  models::ValueNetwork& value() { return value_; }
  agents::OnPolicyRunner& runner() { return runner_; }
  // The one Adam over the policy's and the value network's parameters.
  const nn::Adam& optimizer() const { return *opt_; }

 private:
  PpoSettings settings_;
  torch::Device device_;
  agents::OnPolicyRunner runner_;
  models::DiagonalGaussianPolicy policy_{nullptr};
  models::ValueNetwork value_{nullptr};
  std::vector<torch::Tensor> params_;
  std::unique_ptr<nn::Adam> opt_;
  int64_t total_iterations_;
};

}  // namespace cdm::baselines
