#pragma once
// PETS (Chua et al. 2018, "Deep Reinforcement Learning in a Handful of Trials using Probabilistic
// Dynamics Models"), as mbrl-lib runs it: `warmup_steps` env steps with uniformly random actions,
// then every `train_every` env steps the probabilistic ensemble is refitted to all real transitions,
// and every action is planned by CEM over the ensemble: each candidate sequence is rolled out by
// `particles` particles (ts1, ts_inf or the expectation), scored with the environment's known reward,
// rewards after a predicted termination are zero, and a candidate's value is its particles' mean
// return. All particles of all candidates go through the model in one batched call per planning
// step. `--algo pets`.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "baselines/pets/cem_planner.h"
#include "cdm/agents/algorithm.h"
#include "cdm/agents/off_policy_runner.h"
#include "cdm/agents/run_config.h"
#include "cdm/models/probabilistic_ensemble.h"
#include "cdm/models/probabilistic_trainer.h"

namespace cdm::baselines {

// Section `schedule`. Fields are documented in visit().
struct PetsSchedule : config::Section {
  int64_t warmup_steps = 200;
  int64_t train_every = 50;
  int64_t replay_capacity = 1000000;
  void visit(config::Visitor& v) override;
};

// Sections `schedule`, `planner`, `model`, `model_train`.
struct PetsSettings : agents::AlgorithmSettingsOf<PetsSettings> {
  PetsSchedule schedule;
  CemConfig planner;
  models::ProbabilisticEnsembleConfig model;
  models::ModelTrainingConfig model_train;
  PetsSettings();
  void visit(config::Visitor& v) override;
  void validate() const override;
};

class Pets : public agents::Algorithm {
 public:
  Pets(const agents::RunConfig& config, torch::Device device);

  std::string name() const override { return "pets"; }
  const envs::EnvSpec& env_spec() const override { return runner_.spec(); }
  std::vector<std::string> stat_columns() const override;
  agents::IterationStats iterate() override;
  agents::EvalResult evaluate(int episodes, uint64_t seed) override;
  int64_t env_steps() const override { return runner_.env_steps(); }
  int64_t iteration() const override { return runner_.iteration(); }
  std::string fingerprint() const override;
  void save(torch::serialize::OutputArchive& archive) const override;
  void load(torch::serialize::InputArchive& archive) override;

  // One planned action for `obs` (obs_dim values) written to `action` by `planner`, warm-started
  // from its last plan unless `new_episode`. Training acts with planner(), evaluation with its own.
  void plan(CemPlanner& planner, const double* obs, double* action, bool new_episode);
  // Mean particle returns [P] of action sequences [P, H, m] from `obs` [n] under the model.
  torch::Tensor sequence_values(const torch::Tensor& obs, const torch::Tensor& sequences);

  models::ProbabilisticEnsemble& model() { return model_; }
  agents::OffPolicyRunner& runner() { return runner_; }
  CemPlanner& planner() { return planner_; }
  // Model transitions predicted by plan() so far.
  int64_t model_transitions() const { return model_transitions_; }

 private:
  PetsSettings settings_;
  torch::Device device_;
  agents::OffPolicyRunner runner_;
  models::ProbabilisticEnsemble model_{nullptr};
  std::unique_ptr<models::ProbabilisticTrainer> trainer_;
  CemPlanner planner_, eval_planner_;
  models::Propagator::Mode mode_;
  int64_t model_trainings_ = 0, model_transitions_ = 0;
};

}  // namespace cdm::baselines
