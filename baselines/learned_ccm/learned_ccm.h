#pragma once
// Learned CCM: C3M (Sun, Jha, Fan, "Learning Certified Control using Contraction Metric", CoRL 2020;
// code sundw2014/C3M) adapted to a learned dynamics model, as the penalty on an SAC policy
// (docs/algorithms.md, "Learned CCM"). `--algo learned_ccm`.
//
// The parts and schedule are CDM's, the model-based SAC core (cdm/agents/model_based_sac.h): the
// off-policy runner, the SAC learner on model rollouts mixed with real data, the dynamics ensemble
// and its trainer, the same `schedule` section (CdmSchedule). Only the contraction condition and
// the metric differ:
// - metric: C3M's dual metric W(x) = A(x)ᵀA(x) + w_lb·I from a 1 × 128 tanh network
//   (dual_metric.h), pushed below w_ub·I by C3M's bound hinge;
// - condition: the discrete-time form of C3M's matrix inequality, A_cl W(x) A_clᵀ − α² W(x') ≺ 0,
//   with x' = f(x, π(x)) and the exact closed-loop Jacobian A_cl = ∂f/∂x + ∂f/∂u·∂π/∂x of the
//   combined model Σ_k softmax(w)_k f_k (or of each member, `ccm.jacobian`) closed by the policy's
//   mean action, from n forward-mode passes (condition.h). α is the config field `ccm.alpha`,
//   0.95 per step as CDM's contraction rate (not derived from C3M's λ = 0.5 and the env's dt);
// - loss: C3M's hinge on zᵀ(C + ε·I)z over `ccm.directions` random unit directions per state, plus
//   the bound hinge on zᵀ(W − w_ub·I)z. C3M's two further conditions are written for a known
//   control-affine model ẋ = f(x) + B(x)u with B⊥ an annihilator of B:
//   B⊥ᵀ(−∂_f W + ∂f/∂x W + W ∂f/∂xᵀ + 2λW)B⊥ ≺ 0 and B⊥ᵀ(∂_{b_j}W − ∂b_j/∂x W − W ∂b_j/∂xᵀ)B⊥ = 0
//   for each column b_j of B; a learned black-box model has no such B, so they do not apply and
//   are left out;
// - controller: the SAC policy is the controller; C3M trains its u = u* + K(x)(x − x*) jointly with
//   W, here the policy gets β·(condition hinge) with a fixed β (`ccm.beta`, no adaptation), W and
//   the model frozen, its gradient reaching π through ∂π/∂x and through x' = f(x, π(x)).
//
// One iteration: collect experience (uniform random actions during the warm-up) with SAC updates
// after each step (the policy's CCM term on every `schedule.stability_every`-th, once the model has
// been fitted); then train the ensemble on bootstrap batches, W on the condition and bound hinges
// of replay states (policy and model fixed), and refresh the model rollouts.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "baselines/learned_ccm/condition.h"
#include "baselines/learned_ccm/dual_metric.h"
#include "cdm/agents/algorithm.h"
#include "cdm/agents/model_based_sac.h"
#include "cdm/agents/off_policy_runner.h"
#include "cdm/agents/run_config.h"
#include "cdm/agents/sac.h"
#include "cdm/models/dynamics_ensemble.h"
#include "cdm/nn/adam.h"

namespace cdm::baselines {

// Sections `schedule` (CDM's: metric_updates are W's, stability_batch and stability_every are the
// policy's CCM term's), `sac`, `model`, `model_optim`, `metric` (W), `metric_optim` and `ccm`.
struct LearnedCcmSettings : agents::AlgorithmSettingsOf<LearnedCcmSettings> {
  agents::CdmSchedule schedule;
  agents::SacConfig sac;
  models::DynamicsEnsembleConfig model;
  models::OptimizerConfig model_optim;
  DualMetricConfig metric;
  models::OptimizerConfig metric_optim;
  CcmConfig ccm;

  LearnedCcmSettings();
  void visit(config::Visitor& v) override;
  void validate() const override;
};

class LearnedCcm : public agents::Algorithm {
 public:
  LearnedCcm(const agents::RunConfig& config, torch::Device device);

  std::string name() const override { return "learned_ccm"; }
  const envs::EnvSpec& env_spec() const override { return core_.runner().spec(); }
  std::vector<std::string> stat_columns() const override;
  agents::IterationStats iterate() override;
  agents::EvalResult evaluate(int episodes, uint64_t seed) override;
  int64_t env_steps() const override { return core_.runner().env_steps(); }
  int64_t iteration() const override { return core_.runner().iteration(); }
  std::string fingerprint() const override;
  void save(torch::serialize::OutputArchive& archive) const override;
  void load(torch::serialize::InputArchive& archive) override;
  // The policy's mean action, the combined model and the metric M = W⁻¹ the condition certifies.
  agents::ClosedLoopView closed_loop_view() override;

  // The policy's term β·E[relu(zᵀ(C + εI)z)] at states obs [B, n]: differentiable in the policy's
  // parameters only (W and the model are frozen while it is built).
  torch::Tensor policy_term(models::GaussianPolicy& policy, const torch::Tensor& obs);
  // The closed loop of the learned model and `policy`, linearised at x [B, n].
  ClosedLoopLinearization linearize(models::GaussianPolicy& policy, const torch::Tensor& x);

  const LearnedCcmSettings& settings() const { return settings_; }
  agents::SacLearner& learner() { return core_.sac(); }
  models::DynamicsEnsemble& model() { return core_.model(); }
  DualMetric& metric() { return metric_; }
  nn::Adam& metric_optimizer() { return metric_opt_; }
  const data::ReplayBuffer& replay() const { return core_.runner().replay(); }
  agents::OffPolicyRunner& runner() { return core_.runner(); }
  int64_t model_trainings() const { return core_.model_trainings(); }
  int64_t metric_updates() const { return metric_updates_; }

 private:
  // What one iteration measured (NaN where a quantity was not computed).
  struct Stats {
    double dynamics_loss, metric_loss, condition_loss, bound_loss, violation_fraction;
    double metric_lambda_min, metric_lambda_max;
    agents::ModelBasedSac::SacTotals sac;  // extra loss: the policy's CCM term
  };
  bool term_enabled() const { return settings_.ccm.beta > 0.0 && core_.model_trained(); }
  void sac_update(Stats& stats);
  void train_metric(Stats& stats);

  LearnedCcmSettings settings_;
  torch::Device device_;
  agents::ModelBasedSac core_;
  DualMetric metric_{nullptr};
  nn::Adam metric_opt_;
  int64_t metric_updates_ = 0;
};

}  // namespace cdm::baselines
