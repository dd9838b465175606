#pragma once
// The CDM agent (paper Algorithm 1): the model-based SAC core (model_based_sac.h: the off-policy
// runner, the SAC learner, a dynamics ensemble and short model rollouts, the parts MBPO is made
// of) plus the contraction metric learner and the policy's contraction term. `--algo cdm`.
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
#include "cdm/agents/model_based_sac.h"
#include "cdm/agents/off_policy_runner.h"
#include "cdm/agents/run_config.h"
#include "cdm/agents/sac.h"
#include "cdm/contraction/displacement.h"
#include "cdm/contraction/losses.h"
#include "cdm/contraction/metric_learner.h"
#include "cdm/contraction/stability.h"
#include "cdm/models/contraction_metric.h"
#include "cdm/models/dynamics_ensemble.h"

namespace cdm::agents {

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
  const envs::EnvSpec& env_spec() const override { return core_.runner().spec(); }
  std::vector<std::string> stat_columns() const override;
  IterationStats iterate() override;
  EvalResult evaluate(int episodes, uint64_t seed) override;
  // Adapts β_stab to the evaluation return once the stability term is active (after the warm-up
  // and the first model fit); the loop's evaluations start from one fixed set of states.
  void after_evaluation(const EvalResult& result) override;
  // The policy's mean action, the combined model Σ softmax(w)_k f_k and the learned metric.
  ClosedLoopView closed_loop_view() override;
  int64_t env_steps() const override { return core_.runner().env_steps(); }
  int64_t iteration() const override { return core_.runner().iteration(); }
  std::string fingerprint() const override;
  void save(torch::serialize::OutputArchive& archive) const override;
  void load(torch::serialize::InputArchive& archive) override;

  double beta_stab() const { return stability_.value(); }
  const CdmSettings& settings() const { return settings_; }
  SacLearner& learner() { return core_.sac(); }
  models::DynamicsEnsemble& model() { return core_.model(); }
  models::ContractionMetric& metric() { return metric_; }
  const data::ReplayBuffer& replay() const { return core_.runner().replay(); }
  OffPolicyRunner& runner() { return core_.runner(); }

 private:
  // What one iteration measured (NaN where a quantity was not computed).
  struct Stats {
    double dynamics_loss, metric_loss, contraction_rate, energy_ratio, metric_condition;
    double metric_lambda_min, metric_lambda_max;
    double beta_stab = 0.0;  // the weight the stability term was applied with (0: it did not join)
    ModelBasedSac::SacTotals sac;  // extra loss: the stability term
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
  void train_metric(Stats& stats);

  CdmSettings settings_;
  torch::Device device_;
  ModelBasedSac core_;
  models::ContractionMetric metric_{nullptr};
  std::unique_ptr<contraction::MetricLearner> metric_learner_;
  contraction::AdaptiveStabilityWeight stability_;
};

}  // namespace cdm::agents
