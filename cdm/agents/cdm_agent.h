#pragma once
// The CDM agent (paper Algorithm 1), assembled from the parts MBPO is made of — the off-policy
// runner, the SAC learner, a dynamics ensemble and short model rollouts — plus the contraction
// metric learner and the policy's contraction term. `--algo cdm`.
//
// One iteration: collect experience with the stochastic policy (uniform random actions during the
// warm-up), with SAC updates after each step on a mix of real and model-rollout transitions (plus
// β_stab times the closed-loop contraction term); then train the ensemble on bootstrap batches,
// the metric on virtual displacements, and refresh the H-step model rollouts. β_stab adapts to
// each evaluation return.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "cdm/agents/algorithm.h"
#include "cdm/agents/off_policy_runner.h"
#include "cdm/agents/run_config.h"
#include "cdm/agents/sac.h"
#include "cdm/contraction/displacement.h"
#include "cdm/contraction/losses.h"
#include "cdm/contraction/metric_learner.h"
#include "cdm/contraction/stability.h"
#include "cdm/models/contraction_metric.h"
#include "cdm/models/dynamics_ensemble.h"
#include "cdm/models/ensemble_trainer.h"
#include "cdm/models/model_rollouts.h"

namespace cdm::agents {

// CDM's schedule (section `schedule`): the off-policy schedule plus the model, metric and rollout
// work of each iteration. The `paper` preset (Appendix C.2) uses 10 episodes per iteration with
// 50/25/50 updates; the `efficient` preset trains the model every few hundred steps and runs SAC
// updates after every env step on model rollouts, as MBPO schedules it. Fields are documented in
// visit().
struct CdmSchedule : OffPolicySchedule {
  int model_updates = 200;
  int metric_updates = 50;
  int batch_size = 256;
  int rollout_batch = 2000;
  int rollout_horizon = 5;
  int model_retain_iterations = 5;
  double real_ratio = 0.1;
  int stability_batch = 64;
  int stability_every = 1;
  void visit(config::Visitor& v) override;
};

struct CdmSettings : AlgorithmSettingsOf<CdmSettings> {
  CdmSchedule schedule;
  SacConfig sac;
  models::DynamicsEnsembleConfig model;
  models::OptimizerConfig model_optim;
  models::ContractionMetricConfig metric;
  models::OptimizerConfig metric_optim;
  contraction::ContractionLossConfig contraction;
  contraction::DisplacementConfig displacement;
  contraction::StabilityConfig stability;

  CdmSettings();
  void visit(config::Visitor& v) override;
  void validate() const override;
};

class CdmAgent : public Algorithm {
 public:
  CdmAgent(const RunConfig& config, torch::Device device);

  std::string name() const override { return "cdm"; }
  const envs::EnvSpec& env_spec() const override { return runner_.spec(); }
  std::vector<std::string> stat_columns() const override;
  IterationStats iterate() override;
  EvalResult evaluate(int episodes, uint64_t seed) override;
  // Adapts β_stab to the evaluation return once the stability term is active (after the warm-up
  // and the first model fit); the loop's evaluations start from one fixed set of states.
  void after_evaluation(const EvalResult& result) override;
  // The policy's mean action, the combined model Σ softmax(w)_k f_k and the learned metric.
  ClosedLoopView closed_loop_view() override;
  int64_t env_steps() const override { return runner_.env_steps(); }
  int64_t iteration() const override { return runner_.iteration(); }
  std::string fingerprint() const override;
  void save(torch::serialize::OutputArchive& archive) const override;
  void load(torch::serialize::InputArchive& archive) override;

  double beta_stab() const { return stability_.value(); }
  const CdmSettings& settings() const { return settings_; }
  SacLearner& learner() { return *sac_; }
  models::DynamicsEnsemble& model() { return model_; }
  models::ContractionMetric& metric() { return metric_; }
  const data::ReplayBuffer& replay() const { return runner_.replay(); }
  OffPolicyRunner& runner() { return runner_; }

 private:
  // What one iteration measured (NaN where a quantity was not computed).
  struct Stats {
    double dynamics_loss, metric_loss, contraction_rate, energy_ratio, metric_condition;
    double metric_lambda_min, metric_lambda_max;
    double policy_loss = 0.0, q_loss = 0.0, stability_loss = 0.0;
    double beta_stab = 0.0;  // the weight the stability term was applied with (0: it did not join)
    int sac_updates = 0, stability_updates = 0;
  };
  // The learned model closed by a policy's mean action, as the contraction terms see it.
  struct ClosedLoop {
    contraction::Dynamics f;
    contraction::Controller pi;
    contraction::Tangents tangents;
  };
  ClosedLoop closed_loop(models::GaussianPolicy& policy);
  bool stability_enabled() const;
  void sac_update(Stats& stats);
  void train_model(Stats& stats);
  void train_metric(Stats& stats);
  void refresh_rollouts();

  CdmSettings settings_;
  torch::Device device_;
  OffPolicyRunner runner_;
  std::unique_ptr<SacLearner> sac_;
  models::DynamicsEnsemble model_{nullptr};
  std::unique_ptr<models::EnsembleTrainer> model_trainer_;
  models::ContractionMetric metric_{nullptr};
  std::unique_ptr<contraction::MetricLearner> metric_learner_;
  contraction::AdaptiveStabilityWeight stability_;
  models::ModelRollouts rollouts_;
  int64_t model_trainings_ = 0;
};

}  // namespace cdm::agents
