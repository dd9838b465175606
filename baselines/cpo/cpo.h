#pragma once
// CPO (Achiam, Held, Tamar, Abbeel 2017): constrained policy optimisation for one cost constraint
// J_C(π) ≤ cost_limit (the expected summed cost of an episode). Each iteration: a rollout of the
// on-policy runner (env.cost must be on); J_C and the mean episode length H from the episodes the
// rollout finished (estimate_episode_cost: the last known values when none finished); GAE(λ)
// advantages of the reward and of the cost; the gradients g of the reward surrogate E[ρ·Â]
// (Â normalised) and b of the cost surrogate H·E[ρ·Â_C] (Â_C centred; with the factor H, bᵀx is a
// change of the episode cost, as jachiam/cpo rescales it); the Fisher products by double
// back-propagation of the mean KL (damping `cg_damping`); H⁻¹g and H⁻¹b by conjugate gradients;
// the analytic step of cpo_direction() (a recovery step when no feasible point is in the trust
// region); and a backtracking line search that accepts the first step cpo_accepts_step() accepts
// (KL ≤ max_kl, the cost surrogate's change ≤ max(−c, 0), and a reward that does not decrease only
// when the policy is feasible). The value networks of reward and cost are fitted by Adam regression
// on their GAE returns. `--algo cpo`.

#include <memory>
#include <string>
#include <vector>

#include "baselines/cpo/cpo_step.h"
#include "cdm/agents/algorithm.h"
#include "cdm/agents/on_policy_runner.h"
#include "cdm/agents/run_config.h"
#include "cdm/models/diagonal_gaussian_policy.h"
#include "cdm/nn/adam.h"

namespace cdm::baselines {

// Config section `cpo`. Fields are documented in visit().
struct CpoConfig : config::Section {
  int hidden_width = 64;
  int hidden_layers = 2;
  double gamma = 0.99;
  double gae_lambda = 0.95;
  double cost_gamma = 0.99;
  double cost_lambda = 0.95;
  double cost_limit = 25.0;
  double max_kl = 0.01;
  int cg_iters = 10;
  double cg_damping = 0.1;
  int backtrack_iters = 15;
  double backtrack_coef = 0.8;
  double value_lr = 1e-3;
  int value_epochs = 10;
  int value_minibatches = 32;
  double init_log_std = 0.0;
  void visit(config::Visitor& v) override;
};

// Sections `schedule` (the on-policy runner) and `cpo`.
struct CpoSettings : agents::AlgorithmSettingsOf<CpoSettings> {
  agents::OnPolicySchedule schedule;
  CpoConfig cpo;
  void visit(config::Visitor& v) override;
};

class Cpo : public agents::Algorithm {
 public:
  // env.cost must be on (a ConfigError naming it otherwise).
  Cpo(const agents::RunConfig& config, torch::Device device);

  std::string name() const override { return "cpo"; }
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
  agents::OnPolicyRunner& runner() { return runner_; }

 private:
  // Fits `net` to `targets` on `obs` with its optimiser; returns the last epoch's mean loss.
  double fit_value(models::ValueNetwork& net, nn::Adam& opt, const torch::Tensor& obs, const torch::Tensor& targets);

  CpoSettings settings_;
  torch::Device device_;
  agents::OnPolicyRunner runner_;
  models::DiagonalGaussianPolicy policy_{nullptr};
  models::ValueNetwork value_{nullptr}, cost_value_{nullptr};
  std::vector<torch::Tensor> policy_params_;
  std::unique_ptr<nn::Adam> value_opt_, cost_value_opt_;
  EpisodeCostEstimate episode_estimate_;  // the last J_C and H (estimate_episode_cost)
};

}  // namespace cdm::baselines
