#pragma once
// MBPO (Janner et al. 2019, "When to Trust Your Model"), as published (jannerm/mbpo; mbrl-lib):
// every `iteration_steps` env steps (250) the probabilistic ensemble is retrained on all real
// transitions until early stopping, then `rollout_batch` start states drawn from the real buffer
// are rolled k steps through the elites (TS1: a random elite per row, Gaussian samples; the model
// predicts the reward, the environment's termination function ends rollouts) into a model buffer
// that keeps the last `model_retain_epochs` epochs of rollouts. After each env step SAC makes
// `updates_per_step` (G) updates on batches of which a `real_ratio` share is real data. The
// rollout length k grows linearly from `rollout_min_length` at epoch `rollout_min_epoch` to
// `rollout_max_length` at `rollout_max_epoch` (an epoch = `epoch_steps` env steps, counted from the
// end of the `warmup_steps` exploration steps, as in jannerm/mbpo and mbrl-lib). `--algo mbpo`.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cdm/agents/algorithm.h"
#include "cdm/agents/off_policy_runner.h"
#include "cdm/agents/run_config.h"
#include "cdm/agents/sac.h"
#include "cdm/models/model_rollouts.h"
#include "cdm/models/probabilistic_ensemble.h"
#include "cdm/models/probabilistic_trainer.h"

namespace cdm::baselines {

// Section `schedule`: the off-policy schedule (iteration_steps = the model's retraining interval,
// updates_per_step = G) plus the rollouts. Fields are documented in visit().
struct MbpoSchedule : agents::OffPolicySchedule {
  int64_t rollout_batch = 100000;
  int rollout_min_length = 1;
  int rollout_max_length = 1;
  int rollout_min_epoch = 20;
  int rollout_max_epoch = 150;
  int64_t epoch_steps = 1000;
  int model_retain_epochs = 1;
  double real_ratio = 0.05;
  MbpoSchedule();
  void visit(config::Visitor& v) override;
};

// Sections `schedule`, `sac`, `model`, `model_train`.
struct MbpoSettings : agents::AlgorithmSettingsOf<MbpoSettings> {
  MbpoSchedule schedule;
  agents::SacConfig sac;
  models::ProbabilisticEnsembleConfig model;
  models::ModelTrainingConfig model_train;
  void visit(config::Visitor& v) override;
  void validate() const override;
};

// The rollout length k at `env_steps` (MBPO's linear schedule over the epochs after the warm-up:
// k = min_length up to epoch rollout_min_epoch, then linear, truncated to an integer, to max_length
// at rollout_max_epoch).
int mbpo_rollout_length(const MbpoSchedule& schedule, int64_t env_steps);

class Mbpo : public agents::Algorithm {
 public:
  Mbpo(const agents::RunConfig& config, torch::Device device);

  std::string name() const override { return "mbpo"; }
  const envs::EnvSpec& env_spec() const override { return runner_.spec(); }
  std::vector<std::string> stat_columns() const override;
  agents::IterationStats iterate() override;
  agents::EvalResult evaluate(int episodes, uint64_t seed) override;
  // SAC's mean action over the real replay buffer and the elites' mean next state, under the
  // Euclidean metric.
  agents::ClosedLoopView closed_loop_view() override;
  int64_t env_steps() const override { return runner_.env_steps(); }
  int64_t iteration() const override { return runner_.iteration(); }
  std::string fingerprint() const override;
  void save(torch::serialize::OutputArchive& archive) const override;
  void load(torch::serialize::InputArchive& archive) override;

  agents::SacLearner& learner() { return *sac_; }
  models::ProbabilisticEnsemble& model() { return model_; }
  models::ModelRollouts& rollouts() { return rollouts_; }
  agents::OffPolicyRunner& runner() { return runner_; }

 private:
  // The model buffer's capacity for rollouts of length k.
  int64_t model_capacity(int k) const;

  MbpoSettings settings_;
  torch::Device device_;
  agents::OffPolicyRunner runner_;
  std::unique_ptr<agents::SacLearner> sac_;
  models::ProbabilisticEnsemble model_{nullptr};
  std::unique_ptr<models::ProbabilisticTrainer> trainer_;
  models::ModelRollouts rollouts_;
  int64_t model_trainings_ = 0;
};

}  // namespace cdm::baselines
