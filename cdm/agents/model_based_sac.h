#pragma once
// The model-based SAC core that CDM (cdm_agent.h) and the learned-CCM baseline
// (baselines/learned_ccm) are built on: the off-policy runner, one SAC learner, the dynamics
// ensemble with its trainer, and the buffer of short model rollouts that each SAC batch mixes
// with real transitions (MBPO's schedule, the section `schedule` as CdmSchedule). The algorithms
// add their metric, the metric's training and the policy's extra term.
//
// An iteration, as both algorithms run it:
//
// ~~~
//   collect(step)                      env steps, `updates_per_step` × step() after each (a stop
//                                      request part-way: keep the SAC totals, return)
//   if (ready()) {
//     train_model(); <metric work>; refresh_rollouts(); <spectrum>;
//     policy_updates(step);            `policy_updates` × step()
//   }
// ~~~
// where step() samples sac_batch() and calls sac_update() with the algorithm's extra term.

#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include <torch/torch.h>

#include "cdm/agents/algorithm.h"
#include "cdm/agents/off_policy_runner.h"
#include "cdm/agents/run_config.h"
#include "cdm/agents/sac.h"
#include "cdm/contraction/displacement.h"
#include "cdm/models/dynamics_ensemble.h"
#include "cdm/models/ensemble_trainer.h"
#include "cdm/models/model_rollouts.h"

namespace cdm::agents {

// The schedule (section `schedule`): the off-policy schedule plus the model, metric and rollout
// work of each iteration. CDM's `paper` preset (Appendix C.2) uses 10 episodes per iteration with
// 50/25/50 updates; the `efficient` presets train the model every few hundred steps and run SAC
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
  // Refuses model rollouts of no start states where SAC batches ask for model data.
  void validate() const;
};

class ModelBasedSac {
 public:
  ModelBasedSac(const RunConfig& config, const CdmSchedule& schedule, const SacConfig& sac,
                const models::DynamicsEnsembleConfig& model, const models::OptimizerConfig& model_optim,
                torch::Device device);

  // Sums over the SAC updates of one iteration.
  struct SacTotals {
    double q_loss = 0.0, policy_loss = 0.0, extra_loss = 0.0;
    int updates = 0, extra_updates = 0;
    // Means (NaN without updates).
    double mean_q_loss() const;
    double mean_policy_loss() const;
    double mean_extra_loss() const;
    // As the kValues sums an iteration stopped part-way keeps (OffPolicyRunner::stop_iteration),
    // and back from the first kValues of `values` (counts checked: cdm::Error).
    static constexpr size_t kValues = 5;
    std::vector<double> values() const;
    static SacTotals from_values(const std::vector<double>& values);
  };

  // The env steps of one iteration with the stochastic policy (uniform random actions during the
  // warm-up) and `updates_per_step` calls of `sac_step` after each once ready(). False: a stop
  // request ended it part-way (OffPolicyRunner::collect_iteration).
  bool collect(const std::function<void()>& sac_step);
  // True once the replay buffer holds enough transitions for the model and SAC batches.
  bool ready() const { return runner_.env_steps() >= ready_at(); }
  // `policy_updates` calls of `sac_step` (after the model work of an iteration).
  void policy_updates(const std::function<void()>& sac_step);

  // A SAC batch: real_ratio real transitions, the rest from the model rollouts.
  data::Batch sac_batch();
  // One SAC update on `batch` with the policy's `extra` term (empty: none); adds to `totals`.
  void sac_update(const data::Batch& batch, const ExtraPolicyLoss& extra, SacTotals& totals);

  // Fits the ensemble's normalizers to the whole replay buffer and takes `model_updates` steps on
  // bootstrap minibatches (skipped when model_updates = 0, except for the first fit); returns the
  // mean loss (NaN without steps), checked finite.
  double train_model();
  // The ensemble's input normalization of the state part (mean, std), [n] each: the metric's too.
  std::pair<torch::Tensor, torch::Tensor> state_normalization() const;
  // Refreshes the model rollouts from replay start states with the stochastic policy.
  void refresh_rollouts();
  // Replay states (at most 256) at which the algorithm reports its metric's spectrum.
  torch::Tensor spectrum_states();
  // True once the ensemble has been fitted: the policy's extra term may join.
  bool model_trained() const { return model_trainings_ > 0; }

  // Checks the iteration's SAC losses (and the extra term's, named `extra`) and the parameters of
  // policy, critic and model; throws DivergenceError naming the first that is not finite.
  void check(const SacTotals& totals, const char* extra) const;

  // The learned members as dynamics f_k(x, u) → [K, B, n] and their forward-mode tangents.
  contraction::Dynamics member_dynamics();
  contraction::DynamicsTangent member_tangent();
  // The policy's mean action, the combined model Σ softmax(w)_k f_k and the replay states; the
  // algorithm adds its metric and rate.
  ClosedLoopView closed_loop_view();

  // Runner, learner, ensemble, its optimiser and the model rollouts, as the archive entries
  // `runner`, `sac`, `model`, `model_optim` and `rollouts`. The fit count travels separately
  // (model_trainings()), in the algorithm's counters.
  void save(torch::serialize::OutputArchive& archive) const;
  void load(torch::serialize::InputArchive& archive);
  int64_t model_trainings() const { return model_trainings_; }
  void set_model_trainings(int64_t n) { model_trainings_ = n; }

  OffPolicyRunner& runner() { return runner_; }
  const OffPolicyRunner& runner() const { return runner_; }
  SacLearner& sac() { return *sac_; }
  models::DynamicsEnsemble& model() { return model_; }
  torch::Device device() const { return device_; }

 private:
  int64_t ready_at() const;

  CdmSchedule schedule_;
  int sac_batch_size_;
  int64_t members_;
  torch::Device device_;
  OffPolicyRunner runner_;
  std::unique_ptr<SacLearner> sac_;
  models::DynamicsEnsemble model_{nullptr};
  std::unique_ptr<models::EnsembleTrainer> model_trainer_;
  models::ModelRollouts rollouts_;
  int64_t model_trainings_ = 0;
};

}  // namespace cdm::agents
